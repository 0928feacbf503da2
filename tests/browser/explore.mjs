// scratch: screenshots for coordinates (not committed)
import { chromium } from "playwright-core";
import { createServer } from "node:http";
import { readFileSync, statSync } from "node:fs";
import { join, extname } from "node:path";
const root = "/work/main/dist";
const MIME = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".json": "application/json", ".png": "image/png" };
const server = createServer((req, res) => {
  let p = new URL(req.url, "http://x").pathname; if (p.endsWith("/")) p += "index.html";
  try { const b = readFileSync(join(root, p)); res.writeHead(200, { "content-type": MIME[extname(p)] ?? "application/octet-stream" }); res.end(b); } catch { res.writeHead(404).end(); }
});
await new Promise((r) => server.listen(8111, "127.0.0.1", r));
const ctx = await chromium.launchPersistentContext("/tmp/explore/profile", { executablePath: "/usr/lib/chromium/chromium", headless: true, viewport: { width: 1280, height: 800 }, args: ["--no-sandbox", ...(process.env.JSFLAGS ? [`--js-flags=${process.env.JSFLAGS}`] : [])] });
const page = ctx.pages()[0] ?? (await ctx.newPage());
page.on("console", (m) => console.log("console", m.type(), m.text()));
await page.goto("http://127.0.0.1:8111/");
await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: 60000 });
await page.waitForTimeout(3000);
await page.screenshot({ path: "/tmp/explore/0.png" });
console.log("simulate ms", await page.evaluate(() => { const c = window.wasmBindings.preset_config("comb"); const t = []; for (let i = 0; i < 8; i++) { const s = performance.now(); window.wasmBindings.simulate(c); t.push(performance.now() - s); } return t.map((x) => x.toFixed(1)).join(" "); }));
if (process.env.CEILING) console.log("ceiling", await page.evaluate(async () => {
  const glue = document.querySelector('link[rel=modulepreload]').href;
  const base = JSON.parse(window.wasmBindings.preset_config("comb"));
  const configs = [];
  for (let i = 0; i < 1000; i++) { const c = structuredClone(base); c.delay.seconds = 2 * Math.floor(i / 25) / 39; c.controllers.lambda = 0.1 + 2.9 * (i % 25) / 24; configs.push(JSON.stringify(c)); }
  const src = `self.onmessage = async (e) => { const g = await import(e.data.glue); await g.default({module_or_path: e.data.module}); const s = performance.now(); for (const c of e.data.configs) g.batch_run(c); postMessage(performance.now() - s); }`;
  const url = URL.createObjectURL(new Blob([src], { type: "text/javascript" }));
  const m = window.wasmBindings.default.__wbindgen_wasm_module;
  const one = (cs) => new Promise((res) => { const w = new Worker(url, { type: "module" }); w.onmessage = (e) => { res(e.data); w.terminate(); }; w.postMessage({ glue, module: m, configs: cs }); });
  const s = performance.now();
  const t = await Promise.all([one(configs.filter((_, i) => i % 2 == 0)), one(configs.filter((_, i) => i % 2 == 1))]);
  return `2 workers x 500 runs: ${((performance.now() - s) / 1000).toFixed(2)} s wall, worker times ${t.map((x) => (x / 1000).toFixed(2)).join(" ")} s`;
}));
await page.evaluate(() => { window.__frames = []; const raf = window.requestAnimationFrame.bind(window); window.requestAnimationFrame = (cb) => raf((t) => { const s = performance.now(); cb(t); window.__frames.push([s, performance.now() - s]); }); });
const steps = JSON.parse(process.argv[2] ?? "[]");
let n = 1;
for (const s of steps) {
  if (s.click) await page.mouse.click(...s.click);
  if (s.dbl) await page.mouse.dblclick(...s.dbl);
  if (s.type) await page.keyboard.type(s.type);
  if (s.key) await page.keyboard.press(s.key);
  await page.waitForTimeout(s.wait ?? 1500);
  await page.screenshot({ path: `/tmp/explore/${n++}.png` });
}
if (process.argv[3]) await page.waitForFunction(() => window.auvlabBatch?.finished, null, { timeout: 300000, polling: 500 });
console.log(await page.evaluate(() => JSON.stringify(window.auvlabBatch ?? null)));
console.log(await page.evaluate(() => { const b = window.auvlabBatch; const f = window.__frames.filter(([s]) => s >= b.started && s <= (b.finished ?? 1e12)); return `frames during batch: ${f.length}, busy ${f.reduce((a, x) => a + x[1], 0).toFixed(0)} ms`; }));
await ctx.close(); server.close();
