// Browser test of the script editor (issue 29) against a built web app (dist/ from
// `trunk build --release`).
//
//   node tests/browser/script_editor.mjs [--dist DIR]
//
// Serves DIR (default: dist/ at the repository root) on 127.0.0.1, opens it in headless
// Chromium at 1280×800 (playwright-core, as smoke.mjs) and fails (exit 1) when:
//   * the Script tab, its template picker's Load and ▶ Run do not put the MFAC template into
//     the config the address bar holds (controllers.scripts[0], switched on);
//   * that config, run in the page's wasm (window.wasmBindings.simulate), does not give the
//     script the built-in MFAC's metrics (to 1e-9);
//   * a script with a parse error on line 2, typed into the editor, is run (the address bar's
//     config changes) or its line 2 is not marked (the error line's red background, found in
//     the screenshot's code area);
//   * the link with the script, opened in a fresh page, does not come back with the script;
//   * the page logs a console error or throws.
// It also prints what a comb run with the MFAC script alone takes in wasm (median of 5), a
// figure for the README, not a pass mark. Screenshots: tests/browser/out/script-*.png.
//
// egui draws on a canvas, so widgets are clicked at coordinates (1280×800, the default
// layout); see LAYOUT below and the screenshots when the layout changes.
//
// Environment: CHROMIUM (the real chromium binary, not /usr/bin's wrapper), LOAD_TIMEOUT_MS.

import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

import { chromium } from "playwright-core";

import { CHROMIUM_ARGS, TOLERANCE, close, findChromium, serve } from "./harness.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, "..", "..");
const outDir = join(here, "out");
const LOAD_TIMEOUT_MS = Number(process.env.LOAD_TIMEOUT_MS ?? 60000);
const RUN_TIMEOUT_MS = 60000;
const SETTLE_MS = 1500;

// Where things are at 1280×800 (CSS px), read off the screenshots (script-*.png).
const LAYOUT = {
  scriptTab: { x: 1243, y: 69 },
  pathsTab: { x: 348, y: 69 },
  load: { x: 515, y: 165 },
  run: { x: 666, y: 142 },
  // A point inside the code (to focus it) and the code area's x range.
  code: { x: 800, y: 420 },
  codeX: [380, 1260],
  // The top of code row 1 while the verdict is a one-line parse error, and a row's height.
  firstRowY: 214,
  rowHeight: 15,
};
// The error line's background, light and dark theme (src/app/panels/editor.rs, highlight).
const MARKS = [
  [255, 205, 205],
  [100, 30, 30],
];

const failures = [];
const fail = (msg) => {
  failures.push(msg);
  console.error(`FAIL: ${msg}`);
};
const ok = (msg) => console.log(`ok: ${msg}`);

function parseArgs(argv) {
  const args = { dist: join(repo, "dist") };
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === "--dist" && i + 1 < argv.length) args.dist = resolve(argv[++i]);
    else {
      console.error("usage: node tests/browser/script_editor.mjs [--dist DIR]");
      process.exit(2);
    }
  }
  return args;
}


// The config a link's fragment holds (`#cfg=<base64url JSON>…`), or null.
function linkConfig(hash) {
  const main = hash.replace(/^#/, "").split("&")[0];
  if (!main.startsWith("cfg=")) return null;
  return JSON.parse(Buffer.from(main.slice(4), "base64url").toString("utf8"));
}

// Opens `link` in a fresh page (no saved state) and waits for its first result.
async function openFresh(context, link, errors) {
  const page = await context.newPage();
  page.on("console", (m) => m.type() === "error" && errors.push(`console error: ${m.text()}`));
  page.on("pageerror", (e) => errors.push(`page error: ${e.message}`));
  await page.addInitScript(() => localStorage.clear());
  await page.goto(link, { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
  await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
  await page.waitForFunction(() => (window.auvlabShown?.generation ?? 0) >= 1, null, { timeout: LOAD_TIMEOUT_MS });
  await page.waitForTimeout(SETTLE_MS);
  return page;
}

const generation = (page) => page.evaluate(() => window.auvlabShown?.generation ?? 0);

// Clicks at `at` and waits a few frames.
async function click(page, at) {
  await page.mouse.click(at.x, at.y);
  await page.waitForTimeout(800);
}

// Waits until the page shows a result newer than `after`, and a little more.
async function newResult(page, after) {
  await page.waitForFunction((g) => (window.auvlabShown?.generation ?? 0) > g, after, { timeout: RUN_TIMEOUT_MS });
  await page.waitForTimeout(SETTLE_MS);
}

// The 1-based code rows drawn on the error line's background.
async function markedRows(page, png) {
  const rows = await page.evaluate(
    async ({ b64, marks, x0, x1 }) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const bitmap = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
      const c = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = c.getContext("2d");
      ctx.drawImage(bitmap, 0, 0);
      const { data, width, height } = ctx.getImageData(0, 0, bitmap.width, bitmap.height);
      const ys = [];
      for (let y = 0; y < height; y++) {
        let n = 0;
        for (let x = x0; x < Math.min(x1, width); x++) {
          const i = 4 * (y * width + x);
          const near = (m) => Math.abs(data[i] - m[0]) + Math.abs(data[i + 1] - m[1]) + Math.abs(data[i + 2] - m[2]) < 12;
          if (marks.some(near)) n++;
        }
        if (n > 20) ys.push(y);
      }
      return ys;
    },
    { b64: png.toString("base64"), marks: MARKS, x0: LAYOUT.codeX[0], x1: LAYOUT.codeX[1] },
  );
  // Each contiguous band of such pixel rows is one marked line: its centre gives the row.
  const bands = [];
  for (const y of rows) {
    const last = bands[bands.length - 1];
    if (last && y === last[1] + 1) last[1] = y;
    else bands.push([y, y]);
  }
  return bands.map(([a, b]) => 1 + Math.floor(((a + b) / 2 - LAYOUT.firstRowY) / LAYOUT.rowHeight));
}


async function mfacTemplateRuns(page) {
  await click(page, LAYOUT.scriptTab);
  await page.screenshot({ path: join(outDir, "script-tab.png") });
  await click(page, LAYOUT.load);
  const before = await generation(page);
  await click(page, LAYOUT.run);
  await newResult(page, before);
  const hash = await page.evaluate(() => location.hash);
  await page.screenshot({ path: join(outDir, "script-mfac.png") });
  const cfg = linkConfig(hash);
  const template = readFileSync(join(repo, "assets", "controllers", "mfac.rhai"), "utf8");
  const script = cfg?.controllers?.scripts?.[0];
  if (script?.source !== template || cfg?.controllers?.enabled?.script1 !== true) {
    fail(`Load + Run did not put the MFAC template into the link's config: ${JSON.stringify(script)?.slice(0, 200)}`);
    return null;
  }
  ok(`Load + Run: the link's config holds the MFAC template as "${script.name}", switched on`);
  const metrics = JSON.parse(await page.evaluate((c) => window.wasmBindings.simulate(c), JSON.stringify(cfg)));
  const mine = metrics[script.name];
  const builtin = metrics.MFAC;
  const keys = ["mad_x", "mad_y", "mad_yaw_deg", "control_effort"];
  if (!mine || !builtin || keys.some((k) => !close(mine[k], builtin[k]))) {
    fail(`the script's metrics differ from MFAC's: ${JSON.stringify({ mine, builtin })?.slice(0, 300)}`);
  } else {
    ok(`in wasm the script flies as the built-in MFAC: MAD_x ${mine.mad_x} m, effort ${mine.control_effort}`);
  }
  await click(page, LAYOUT.pathsTab);
  // The Paths view draws every lane; give a busy machine time to paint it.
  await page.waitForTimeout(SETTLE_MS);
  await page.screenshot({ path: join(outDir, "script-paths.png") });
  await click(page, LAYOUT.scriptTab);
  return { hash, cfg };
}

// The wasm's time for a comb run with the MFAC script alone (median of 5), in ms.
async function wasmTiming(page, cfg) {
  const alone = structuredClone(cfg);
  for (const k of Object.keys(alone.controllers.enabled)) alone.controllers.enabled[k] = k === "script1";
  return page.evaluate((c) => {
    const ms = [];
    for (let i = 0; i < 5; i++) {
      const t = performance.now();
      window.wasmBindings.simulate(c);
      ms.push(performance.now() - t);
    }
    return ms.sort((a, b) => a - b)[2];
  }, JSON.stringify(alone));
}

async function brokenScriptIsMarked(page, hash) {
  await click(page, LAYOUT.code);
  await page.keyboard.press("Control+A");
  await page.keyboard.type("let a = 1.0;\nlet oops = ;\n[a, 0.0, 0.0]\n");
  await page.waitForTimeout(400);
  await click(page, LAYOUT.run);
  await page.waitForTimeout(SETTLE_MS);
  const png = await page.screenshot({ path: join(outDir, "script-parse-error.png") });
  if ((await page.evaluate(() => location.hash)) !== hash) {
    fail("a script that does not parse was run (the link's config changed)");
  } else {
    ok("a script that does not parse is not run (the link still holds the last good one)");
  }
  const rows = await markedRows(page, png);
  if (rows.length === 1 && rows[0] === 2) ok("its error line, line 2, is marked");
  else fail(`the marked code rows are ${JSON.stringify(rows)}, not [2] (see script-parse-error.png)`);
}

async function linkReopens(context, url, hash, cfg, errors) {
  const page = await openFresh(context, url + hash, errors);
  try {
    const again = linkConfig(await page.evaluate(() => location.hash));
    const same = JSON.stringify(again?.controllers?.scripts) === JSON.stringify(cfg.controllers.scripts);
    if (same) ok("the link with the script reopens with it");
    else fail(`the reopened link lost its script: ${JSON.stringify(again?.controllers?.scripts)?.slice(0, 200)}`);
    await click(page, LAYOUT.scriptTab);
    await page.screenshot({ path: join(outDir, "script-reopened.png") });
  } finally {
    await page.close();
  }
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  mkdirSync(outDir, { recursive: true });
  const root = resolve(args.dist);
  if (!existsSync(join(root, "index.html"))) {
    console.error(`script_editor.mjs: ${root}/index.html does not exist: run \`trunk build --release\` first`);
    process.exit(2);
  }
  const server = await serve(root);
  const url = `http://127.0.0.1:${server.address().port}/`;
  const userDataDir = mkdtempSync(join(tmpdir(), "auvlab-chromium-"));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: findChromium("script_editor.mjs"),
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: CHROMIUM_ARGS,
  });
  const errors = [];
  try {
    const page = await openFresh(context, url, errors);
    const shown = await mfacTemplateRuns(page);
    if (shown) {
      const ms = await wasmTiming(page, shown.cfg);
      console.log(`  wasm: a comb run with the MFAC script alone takes ${ms.toFixed(1)} ms (median of 5)`);
      await brokenScriptIsMarked(page, shown.hash);
      await linkReopens(context, url, shown.hash, shown.cfg, errors);
    }
  } finally {
    await context.close().catch(() => {});
    server.close();
    rmSync(userDataDir, { recursive: true, force: true });
  }
  for (const e of errors) fail(e);
  if (failures.length) {
    console.error(`script_editor.mjs: ${failures.length} failure(s)`);
    process.exit(1);
  }
  console.log("script_editor.mjs: all passed");
}

main().catch((e) => {
  console.error(`script_editor.mjs: ${e.stack ?? e}`);
  process.exit(1);
});
