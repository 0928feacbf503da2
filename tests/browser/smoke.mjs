// Browser smoke test of the built web app (dist/ from `trunk build --release`).
//
//   node tests/browser/smoke.mjs [--dist DIR | --url URL] [--native-metrics FILE] [--native-config FILE]
//                                [--native-sweep FILE]
//
// Serves DIR (default: dist/ at the repository root) on 127.0.0.1 on a free port, opens it in
// headless Chromium (Debian's `chromium` package, driven by playwright-core) and fails (exit 1)
// when:
//   * the page logs a console error or throws (an eframe panic logs "panicked …"), or a request
//     fails;
//   * #loading is still there after LOAD_TIMEOUT_MS (the app did not start);
//   * the canvas is blank (screenshot in tests/browser/out/page.png);
//   * window.wasmBindings.simulate(preset_config("comb")) does not give the same metrics as the
//     native CLI (`auvlab run --config comb.json --format json`, the file given by
//     --native-metrics or $AUVLAB_NATIVE_METRICS), to 1e-9 absolute/relative;
//   * simulate("{") does not throw an Error about the config, or the page dies afterwards.
//   * dragging the λ slider does not show a new result (the drag-to-frame time is printed, a
//     figure for the README, not a pass mark);
//   * File → Copy link does not copy what the address bar holds (config or lesson, pins,
//     presentation mode), or the copied link, opened in a new page, does not come back to the
//     same state (config JSON, pins, lesson, presentation);
//   * a 1,000-run sweep of the comb started from the Sweep tab does not finish in Web Workers
//     (its time, and the native CLI's for the same sweep from --native-sweep, are printed: a
//     figure for the README, not a pass mark), or, in a page without `Worker`, a small sweep
//     does not finish in the page itself;
// Without native metrics the cross-check is skipped with a notice (the rest still runs).
// --url tests a page that is already served instead, e.g. `trunk serve`'s http://127.0.0.1:8080/
// (a dev build from dist/ needs `trunk serve`: its live-reload script wants Trunk's websocket).
//
// Environment: CHROMIUM (path of the real chromium binary, not /usr/bin's wrapper script),
// LOAD_TIMEOUT_MS (default 60000), MIN_COLOURS (default 16).

import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

import { chromium } from "playwright-core";

import { CHROMIUM_ARGS, TOLERANCE, compare, findChromium, serve } from "./harness.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const repo = resolve(here, "..", "..");
const outDir = join(here, "out");

const LOAD_TIMEOUT_MS = Number(process.env.LOAD_TIMEOUT_MS ?? 60000);
const SIMULATE_TIMEOUT_MS = 60000;
const SETTLE_MS = 3000;
const MIN_COLOURS = Number(process.env.MIN_COLOURS ?? 16);

// ---------------------------------------------------------------------------------------------
// Arguments

function parseArgs(argv) {
  const args = {
    dist: join(repo, "dist"),
    url: null,
    nativeMetrics: process.env.AUVLAB_NATIVE_METRICS || null,
    nativeConfig: process.env.AUVLAB_NATIVE_CONFIG || null,
    nativeSweep: process.env.AUVLAB_NATIVE_SWEEP || null,
  };
  for (let i = 0; i < argv.length; i++) {
    const next = () => {
      if (i + 1 >= argv.length) usage(`${argv[i]} needs a value`);
      return argv[++i];
    };
    switch (argv[i]) {
      case "--dist": args.dist = resolve(next()); break;
      case "--url": args.url = next(); break;
      case "--native-metrics": args.nativeMetrics = resolve(next()); break;
      case "--native-config": args.nativeConfig = resolve(next()); break;
      case "--native-sweep": args.nativeSweep = resolve(next()); break;
      case "-h": case "--help": usage(); break;
      default: usage(`unknown argument ${argv[i]}`);
    }
  }
  return args;
}

function usage(problem) {
  if (problem) console.error(`smoke.mjs: ${problem}`);
  console.error("usage: node tests/browser/smoke.mjs [--dist DIR | --url URL] [--native-metrics FILE] [--native-config FILE] [--native-sweep FILE]");
  process.exit(problem ? 2 : 0);
}

// ---------------------------------------------------------------------------------------------
// Failures are collected so that one run reports everything it found.

const failures = [];
let passed = 0;
function fail(msg) {
  failures.push(msg);
  console.error(`FAIL: ${msg}`);
}
function ok(msg) {
  passed += 1;
  console.log(`ok: ${msg}`);
}
const t0 = Date.now();
const elapsed = () => `${((Date.now() - t0) / 1000).toFixed(1)} s`;

// ---------------------------------------------------------------------------------------------
// Chromium


// ---------------------------------------------------------------------------------------------
// Metrics comparison

// Resolves to the promise's value, or rejects after ms.
function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what} did not finish within ${ms / 1000} s`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

// ---------------------------------------------------------------------------------------------

async function main() {
  const args = parseArgs(process.argv.slice(2));
  mkdirSync(outDir, { recursive: true });
  let server = null;
  let url = args.url;
  if (!url) {
    const root = resolve(args.dist);
    if (!existsSync(join(root, "index.html"))) {
      console.error(`smoke.mjs: ${root}/index.html does not exist: run \`trunk build --release\` first`);
      process.exit(2);
    }
    server = await serve(root);
    url = `http://127.0.0.1:${server.address().port}/`;
    console.log(`serving ${root} at ${url}`);
  } else {
    console.log(`testing ${url}`);
  }

  const executablePath = findChromium("smoke.mjs");
  const userDataDir = mkdtempSync(join(tmpdir(), "auvlab-chromium-"));
  console.log(`chromium: ${executablePath}`);
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    acceptDownloads: true,
    viewport: { width: 1280, height: 800 },
    args: CHROMIUM_ARGS,
  });

  try {
    await run(context, url, args);
  } finally {
    await context.close().catch(() => {});
    server?.close();
    rmSync(userDataDir, { recursive: true, force: true });
  }

  if (failures.length > 0) {
    console.error(`\nbrowser smoke test FAILED (${failures.length} problem(s), ${elapsed()}):`);
    for (const f of failures) console.error(`  - ${f}`);
    console.log(`browser: ${passed} passed, ${failures.length} failed`);
    process.exit(1);
  }
  console.log(`\nbrowser smoke test passed (${elapsed()})`);
  console.log(`browser: ${passed} passed, 0 failed`);
}

async function run(context, url, args) {
  const page = context.pages()[0] ?? (await context.newPage());
  const errors = [];
  page.on("console", (msg) => {
    const text = msg.text();
    if (msg.type() === "error") {
      errors.push(`console error: ${text}`);
      console.error(`  [console.error] ${text}`);
    } else if (msg.type() === "warning") {
      console.log(`  [console.warn] ${text}`);
    }
  });
  page.on("pageerror", (err) => {
    errors.push(`page error: ${err.message}`);
    console.error(`  [pageerror] ${err.message}`);
  });
  page.on("requestfailed", (req) => {
    errors.push(`request failed: ${req.url()} (${req.failure()?.errorText})`);
  });
  page.on("response", (res) => {
    if (res.status() >= 400) errors.push(`HTTP ${res.status()} for ${res.url()}`);
  });
  page.on("crash", () => errors.push("the page crashed"));

  // 1. The app starts: #loading disappears.
  await page.goto(url, { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
  try {
    await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
    ok(`the app started (#loading removed) after ${elapsed()}`);
  } catch {
    const text = await page.evaluate(() => document.getElementById("loading")?.textContent ?? "").catch(() => "?");
    fail(`the app did not start within ${LOAD_TIMEOUT_MS / 1000} s; #loading says: ${JSON.stringify(text)}`);
  }

  // 2. The canvas draws: give it a few frames, then look at a screenshot.
  await page.waitForTimeout(SETTLE_MS);
  const canvas = await page.evaluate(() => {
    const c = document.getElementById("auvlab_canvas");
    if (!c) return null;
    const r = c.getBoundingClientRect();
    return { width: c.width, height: c.height, cssWidth: r.width, cssHeight: r.height, inner: [innerWidth, innerHeight] };
  });
  if (!canvas) {
    fail("the page has no #auvlab_canvas");
  } else if (canvas.width === 0 || canvas.height === 0 || canvas.cssWidth < canvas.inner[0] - 1 || canvas.cssHeight < canvas.inner[1] - 1) {
    fail(`the canvas does not fill the window: ${JSON.stringify(canvas)}`);
  } else {
    ok(`canvas ${canvas.width}×${canvas.height} px, fills the ${canvas.inner[0]}×${canvas.inner[1]} window`);
  }
  const shotPath = join(outDir, "page.png");
  const png = await page.screenshot({ path: shotPath });
  const stats = await pixelStats(context, png);
  const pageBg = [0x0b, 0x1f, 0x3a]; // body background in web/index.html
  const bgShare = stats.counts[rgbKey(pageBg)] / stats.pixels || 0;
  console.log(
    `  screenshot ${shotPath}: ${stats.width}×${stats.height}, ${stats.colours} colours, ` +
      `${(100 * stats.topShare).toFixed(2)}% in the most common one, ${(100 * bgShare).toFixed(2)}% page background`,
  );
  if (stats.colours < MIN_COLOURS) {
    fail(`the canvas looks blank: ${stats.colours} colours in the screenshot (want ≥ ${MIN_COLOURS}); see ${shotPath}`);
  } else if (bgShare > 0.95) {
    fail(`the canvas looks blank: ${(100 * bgShare).toFixed(1)}% of the screenshot is the page background; see ${shotPath}`);
  } else {
    ok(`the canvas drew (${stats.colours} colours)`);
  }

  // 3. wasm and native give the same metrics.
  const hasBindings = await page
    .waitForFunction(() => typeof window.wasmBindings?.simulate === "function", null, { timeout: 10000 })
    .then(() => true)
    .catch(() => false);
  if (!hasBindings) {
    fail("window.wasmBindings.simulate is not a function (Trunk's binding name, or the export, changed?)");
  } else {
    await crossCheck(page, args);
    await badInput(page);
  }

  // 4. File → Export results (CSV) downloads at the first click, with no dialog in between.
  await csvDownload(page);

  // 5. A 1,000-run sweep runs in Web Workers (timed against the native CLI's).
  await workerSweep(page, args);

  // 6. Dragging λ re-simulates: the time from each pointermove to the end of the frame that
  // shows its result, on both paper scenarios (a figure, printed; issue 16 asks for ≤ 16 ms).
  await dragTiming(page, "comb");
  try {
    const hexagon = await page.evaluate(() => window.wasmBindings.preset_config("hexagon"));
    await page.goto(url + "#cfg=" + Buffer.from(hexagon).toString("base64url"), { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.reload({ waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
    await page.waitForTimeout(SETTLE_MS);
    await dragTiming(page, "hexagon");
  } catch (e) {
    fail(`opening the hexagon for the drag timing failed: ${e.message}`);
  }
  // The comb again with the PJM tab open, which draws the true Jacobian: a drag's runs leave
  // it out there too and the run with it follows on release (issue 30 asks for ≤ 33 ms).
  try {
    const comb = JSON.parse(await page.evaluate(() => window.wasmBindings.preset_config("comb")));
    comb.recording.true_pjm = true;
    await page.goto(url + "#cfg=" + Buffer.from(JSON.stringify(comb)).toString("base64url"), { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.reload({ waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
    await page.waitForTimeout(SETTLE_MS);
    await page.mouse.click(PJM_TAB.x, PJM_TAB.y);
    await page.waitForTimeout(SETTLE_MS);
    await dragTiming(page, "comb-pjm-tab");
  } catch (e) {
    fail(`opening the PJM tab for the drag timing failed: ${e.message}`);
  }

  // 7. A link to a lesson opens it (screenshot for a look: tests/browser/out/lesson-1.png).
  try {
    await page.goto(url + "#lesson=1", { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.reload({ waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
    await page.waitForTimeout(SETTLE_MS);
    const hash = await page.evaluate(() => location.hash);
    await page.screenshot({ path: join(outDir, "lesson-1.png") });
    if (hash === "#lesson=1") ok("#lesson=1 opened and kept the lesson's link (screenshot lesson-1.png)");
    else fail(`#lesson=1 became ${JSON.stringify(hash)} after the lesson's run`);
  } catch (e) {
    fail(`opening #lesson=1 failed: ${e.message}`);
  }

  // 8. File → Copy link carries everything: config, pins and presentation; lesson, pins and
  // presentation.
  await copyLinkRoundTrip(context, page, url);

  // 9. Without Web Workers a sweep still runs, stepped in the page's frames.
  await sweepWithoutWorkers(context, url, errors);

  for (const e of errors) fail(e);
  if (errors.length === 0) ok("no console errors, page errors or failed requests");
}

// ---------------------------------------------------------------------------------------------
// File → Copy link (issue 28): the copied link (window.auvlabCopied, which the web platform
// sets beside the clipboard) holds exactly what the address bar holds, and a new page opened
// with it shows the same state.

// Where File and its Copy link item are in presentation mode (zoom 1.4): the menu bar's
// coordinates times 1.4 (see FILE_MENU), the item found on file-menu-present.png.
const PRESENT_ZOOM = 1.4;
const COPY_LINK_ITEM = { x: 210, y: 262 };

// The state a fragment holds: {main, config, pins, lesson, present}, with config and pins
// decoded from their base64url JSON.
function fragmentState(fragment) {
  const parts = fragment.replace(/^#/, "").split("&");
  const state = { config: null, pins: [], lesson: null, present: false };
  const decode = (b64) => JSON.parse(Buffer.from(b64, "base64url").toString("utf8"));
  parts.forEach((part, i) => {
    if (part === "present") state.present = true;
    else if (part.startsWith("pins=")) state.pins = decode(part.slice(5));
    else if (i === 0 && part.startsWith("cfg=")) state.config = decode(part.slice(4));
    else if (i === 0 && part.startsWith("lesson=")) state.lesson = Number(part.slice(7));
  });
  return state;
}

// Opens `link` in a fresh page (no saved state), waits for its run, and returns the page and
// its address bar's fragment.
async function openFresh(context, link) {
  const page = await context.newPage();
  await page.addInitScript(() => localStorage.clear());
  await page.goto(link, { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
  await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
  await page.waitForFunction(() => (window.auvlabShown?.generation ?? 0) >= 1, null, { timeout: LOAD_TIMEOUT_MS });
  await page.waitForTimeout(SETTLE_MS);
  return { page, hash: await page.evaluate(() => location.hash) };
}

async function copyLinkCase(context, url, name, fragment) {
  const { page, hash } = await openFresh(context, url + fragment);
  try {
    await page.evaluate(() => { window.auvlabCopied = undefined; });
    await page.mouse.click(Math.round(FILE_MENU.x * PRESENT_ZOOM), Math.round(FILE_MENU.y * PRESENT_ZOOM));
    await page.waitForTimeout(1500);
    await page.screenshot({ path: join(outDir, `file-menu-present-${name}.png`) });
    await page.mouse.click(COPY_LINK_ITEM.x, COPY_LINK_ITEM.y);
    await page.waitForFunction(() => typeof window.auvlabCopied === "string", null, { timeout: 10000 });
    const copied = await page.evaluate(() => window.auvlabCopied);
    const copiedHash = "#" + (copied.split("#")[1] ?? "");
    const asked = fragmentState(fragment);
    const got = fragmentState(copiedHash);
    // The app writes configs in its own form: the copied state is compared with what was
    // asked for by its parts, and with the reopened page exactly.
    const want = got;
    const bar = fragmentState(hash);
    const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
    if (!copied.startsWith(url)) {
      fail(`Copy link (${name}) copied ${JSON.stringify(copied.slice(0, 80))}, which is not a link to ${url}`);
      return;
    }
    if (!same(got, bar)) {
      fail(`Copy link (${name}) copied ${JSON.stringify(copiedHash.slice(0, 60))}…, not what the address bar holds (${JSON.stringify(hash.slice(0, 60))}…)`);
      return;
    }
    const { page: second, hash: reopened } = await openFresh(context, copied);
    await second.screenshot({ path: join(outDir, `copied-link-${name}.png`) });
    await second.close();
    const again = fragmentState(reopened);
    const checks = [
      ["the copied config", (asked.config === null) === (got.config === null) && (asked.config?.controllers?.lambda ?? null) === (got.config?.controllers?.lambda ?? null)],
      ["the copied pins", got.pins.length === asked.pins.length && got.pins.every((p, i) => p.delay.seconds === asked.pins[i].delay.seconds)],
      ["the copied lesson", got.lesson === asked.lesson],
      ["config JSON", same(again.config, want.config)],
      ["pins", same(again.pins, want.pins) && want.pins.length > 0],
      ["lesson", again.lesson === want.lesson],
      ["presentation", again.present === want.present && want.present],
    ];
    const bad = checks.filter(([, okay]) => !okay).map(([what]) => what);
    if (bad.length > 0) {
      fail(`the copied link (${name}), opened in a new page, differs in: ${bad.join(", ")}`);
    } else {
      ok(`Copy link (${name}) holds what the address bar holds, and a new page opens to the same config, ${want.pins.length} pin(s), lesson ${want.lesson ?? "none"} and presentation mode`);
    }
  } catch (e) {
    fail(`Copy link (${name}) failed: ${e.message} (see ${join(outDir, `file-menu-present-${name}.png`)})`);
  } finally {
    await page.close();
  }
}

async function copyLinkRoundTrip(context, page, url) {
  const encode = (v) => Buffer.from(JSON.stringify(v)).toString("base64url");
  const hexagon = JSON.parse(await page.evaluate(() => window.wasmBindings.preset_config("hexagon")));
  const comb = JSON.parse(await page.evaluate(() => window.wasmBindings.preset_config("comb")));
  const mine = { ...hexagon, controllers: { ...hexagon.controllers, lambda: 1.5 } };
  const pinned = { ...comb, delay: { ...comb.delay, seconds: 0.6 } };
  // The app writes configs in its own order and form; the round trip compares what it wrote.
  await copyLinkCase(context, url, "config", `#cfg=${encode(mine)}&pins=${encode([pinned, hexagon])}&present`);
  await copyLinkCase(context, url, "lesson", `#lesson=3&pins=${encode([pinned])}&present`);
}

// Opens the app in a page whose `Worker` is gone, runs a 2 × 2 sweep, and checks that it
// finished in the page, saying so.
async function sweepWithoutWorkers(context, url, errors) {
  const page = await context.newPage();
  page.on("pageerror", (err) => errors.push(`page error (no workers): ${err.message}`));
  page.on("console", (msg) => {
    if (msg.type() === "error") errors.push(`console error (no workers): ${msg.text()}`);
  });
  try {
    // A fresh state too (the earlier steps left a lesson open, which moves the tabs).
    await page.addInitScript(() => { delete window.Worker; localStorage.clear(); });
    await page.goto(url, { waitUntil: "load", timeout: LOAD_TIMEOUT_MS });
    await page.waitForFunction(() => !document.getElementById("loading"), null, { timeout: LOAD_TIMEOUT_MS });
    await page.waitForTimeout(SETTLE_MS);
    const b = await runSweep(page, [2, 2], "no-workers");
    if (b.done !== 4) fail(`without workers the sweep reported ${b.done} of 4 runs done`);
    else if (!b.place.startsWith("in this tab")) fail(`without workers the sweep ran ${JSON.stringify(b.place)}`);
    else ok(`without Web Workers a 4-run sweep ran ${b.place}`);
  } catch (e) {
    await page.screenshot({ path: join(outDir, "no-workers-failed.png") }).catch(() => {});
    fail(`the sweep without workers failed: ${e.message} (see ${join(outDir, "no-workers-failed.png")})`);
  } finally {
    await page.close().catch(() => {});
  }
}

// The Sweep tab, its two "steps" fields and its Run button (see tests/browser/out/sweep.png).
const SWEEP_TAB = { x: 1085, y: 69 };
const PATHS_TAB = { x: 347, y: 69 };
const SWEEP_STEPS_X = { x: 690, y: 135 };
const SWEEP_STEPS_Y = { x: 690, y: 158 };
const SWEEP_RUN = { x: 540, y: 181 };
// The sweep the README's benchmark table quotes: d from 0 to 2 s in 40 steps × λ from 0.1
// to 3 in 25 (the tab's default ranges), 1,000 comb runs, three controllers each.
const SWEEP_STEPS = [40, 25];
const SWEEP_TIMEOUT_MS = 300000;

// Sets the sweep's steps by typing into the fields, clicks Run, and waits for the app's
// window.auvlabBatch (src/web/mod.rs) to report the batch finished; prints its time, where it
// ran, and the native CLI's time for the same sweep (--native-sweep: {"runs", "seconds",
// "threads"}, written by scripts/test.sh).
async function workerSweep(page, args) {
  try {
    const b = await runSweep(page, SWEEP_STEPS, "sweep");
    const runs = SWEEP_STEPS[0] * SWEEP_STEPS[1];
    const seconds = (b.finished - b.started) / 1000;
    let native = "";
    if (args.nativeSweep) {
      const n = JSON.parse(readFileSync(args.nativeSweep, "utf8"));
      native = `; the native CLI took ${n.seconds.toFixed(2)} s on ${n.threads} threads (browser/native ${(seconds / n.seconds).toFixed(2)}×)`;
    }
    const pacing = b.refresh_s != null ? `; progress painted every ${b.refresh_s.toFixed(1)} s, a frame took ${b.frame_s.toFixed(2)} s` : "";
    console.log(`  sweep of ${b.runs} comb runs ${b.place}: ${seconds.toFixed(2)} s${native}${pacing} (screenshots sweep*.png)`);
    await page.mouse.click(PATHS_TAB.x, PATHS_TAB.y);
    await page.waitForTimeout(1000);
    if (b.done !== runs) fail(`the sweep reported ${b.done} of ${runs} runs done`);
    else if (!b.place.includes("Web Workers")) fail(`the sweep did not run in Web Workers but ${b.place}`);
    else ok(`a ${runs}-run sweep ran ${b.place} to the end`);
  } catch (e) {
    await page.screenshot({ path: join(outDir, "sweep-failed.png") }).catch(() => {});
    fail(`the worker sweep failed: ${e.message} (see ${join(outDir, "sweep-failed.png")})`);
  }
}

// On the Sweep tab, types the two axes' steps, clicks Run and waits for window.auvlabBatch to
// report the end; screenshots NAME.png (set up), NAME-running.png and NAME-done.png.
async function runSweep(page, steps, name) {
  await page.mouse.click(SWEEP_TAB.x, SWEEP_TAB.y);
  await page.waitForTimeout(1000);
  for (const [field, n] of [[SWEEP_STEPS_X, steps[0]], [SWEEP_STEPS_Y, steps[1]]]) {
    await page.mouse.click(field.x, field.y);
    await page.waitForTimeout(500);
    await page.keyboard.press("Control+A");
    await page.keyboard.type(String(n));
    await page.keyboard.press("Enter");
    await page.waitForTimeout(500);
  }
  await page.screenshot({ path: join(outDir, `${name}.png`) });
  const runs = steps[0] * steps[1];
  await page.mouse.click(SWEEP_RUN.x, SWEEP_RUN.y);
  await page.waitForFunction((n) => window.auvlabBatch?.runs === n, runs, { timeout: 10000 });
  await page.waitForTimeout(2000);
  await page.screenshot({ path: join(outDir, `${name}-running.png`) });
  await page.waitForFunction(() => window.auvlabBatch?.finished != null, null, { timeout: SWEEP_TIMEOUT_MS, polling: 250 });
  const b = await page.evaluate(() => window.auvlabBatch);
  await page.waitForTimeout(1500);
  await page.screenshot({ path: join(outDir, `${name}-done.png`) });
  return b;
}

// Where the λ slider's handle is drawn at λ = 0.56 (see tests/browser/out/page.png).
const LAMBDA_HANDLE = { x: 128, y: 293 };
// The "PJM traces" tab in the central panel's tab row (1280×800).
const PJM_TAB = { x: 770, y: 69 };
const DRAGS = 20;

// Presses the λ handle, then moves it 4 px right and left DRAGS times, each time waiting for
// the app's window.auvlabShown (src/web.rs) to count a new result; prints the median time from
// the pointermove event to the end of the frame that shows its result, and to the start of the
// frame after it (which waits for the browser to draw that one).
async function dragTiming(page, scenario) {
  try {
    await page.evaluate(() => {
      window.__moves = [];
      document
        .getElementById("auvlab_canvas")
        .addEventListener("pointermove", (e) => window.__moves.push(e.timeStamp), { capture: true });
      // Time the app's own work per frame (eframe runs each frame in a requestAnimationFrame
      // callback), to tell it apart from the browser's painting between frames.
      window.__frames = [];
      const raf = window.requestAnimationFrame.bind(window);
      window.requestAnimationFrame = (cb) =>
        raf((t) => {
          const start = performance.now();
          cb(t);
          window.__frames.push([start, performance.now() - start]);
        });
    });
    const shown = () => page.evaluate(() => window.auvlabShown?.generation ?? -1);
    let x = LAMBDA_HANDLE.x;
    await page.mouse.move(x, LAMBDA_HANDLE.y);
    await page.mouse.down();
    // The press itself may set λ to the value under the pointer: let that run finish.
    await page.waitForTimeout(1000);
    const ms = [];
    const frames = [];
    const busy = [];
    const drawn = [];
    for (let i = 0; i < DRAGS; i++) {
      const before = await shown();
      await page.evaluate(() => { window.__moves.length = 0; });
      x += i % 2 === 0 ? 4 : -4;
      await page.mouse.move(x, LAMBDA_HANDLE.y);
      await page.waitForFunction((g) => (window.auvlabShown?.generation ?? -1) > g, before, { timeout: 15000, polling: "raf" });
      const t = await page.evaluate(() => {
        const move = window.__moves[0];
        const at = window.auvlabShown.at;
        const during = window.__frames.filter(([start]) => start >= move && start <= at);
        return { at, move, frames: during.length, busy: during.reduce((sum, f) => sum + f[1], 0) };
      });
      if (typeof t.move !== "number") throw new Error("the page saw no pointermove event");
      // The next frame cannot start before the browser has drawn this one (software WebGL
      // on a machine without a GPU: the bulk of the wait).
      const next = await page
        .waitForFunction((at) => window.__frames.find(([start]) => start > at)?.[0], t.at, { timeout: 5000, polling: "raf" })
        .then((h) => h.jsonValue());
      ms.push(t.at - t.move);
      drawn.push(next - t.move);
      frames.push(t.frames);
      busy.push(t.busy);
      await page.waitForTimeout(50);
    }
    await page.mouse.up();
    await page.screenshot({ path: join(outDir, `drag-${scenario}.png`) });
    const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
    console.log(
      `  drag λ to frame (${scenario}, three controllers): median ${median(ms).toFixed(1)} ms of ${DRAGS} ` +
        `(min ${Math.min(...ms).toFixed(1)}, max ${Math.max(...ms).toFixed(1)}) to the end of the frame that draws ` +
        `the result, over a median of ${median(frames)} frame(s) taking ${median(busy).toFixed(1)} ms of the ` +
        `app's own work; the browser had drawn it, and the next frame started, a median ` +
        `${median(drawn).toFixed(1)} ms after the drag (screenshot drag-${scenario}.png)`,
    );
    ok(`dragging λ re-simulated and showed the ${scenario} result ${DRAGS} times`);
  } catch (e) {
    await page.mouse.up().catch(() => {});
    fail(`dragging λ on the ${scenario} did not show new results: ${e.message}`);
  }
}

async function crossCheck(page, args) {
  let result;
  try {
    result = await withTimeout(
      page.evaluate(() => {
        const config = window.wasmBindings.preset_config("comb");
        // One run for the cross-check, then 14 more for the median (a benchmark figure, not
        // a pass/fail: README, Benchmarks).
        const times = [];
        let metrics = null;
        for (let i = 0; i < 15; i++) {
          const start = performance.now();
          metrics = window.wasmBindings.simulate(config);
          times.push(performance.now() - start);
        }
        times.sort((a, b) => a - b);
        return { config, metrics, ms: times[7] };
      }),
      SIMULATE_TIMEOUT_MS,
      'simulate(preset_config("comb")) in the page',
    );
  } catch (e) {
    fail(`simulate(preset_config("comb")) failed in the page: ${e.message}`);
    return;
  }
  console.log(`  wasm simulate(comb), three controllers, metrics only: median ${result.ms.toFixed(1)} ms of 15`);
  let wasmMetrics;
  try {
    wasmMetrics = JSON.parse(result.metrics);
  } catch (e) {
    fail(`simulate() did not return JSON: ${e.message}: ${result.metrics.slice(0, 200)}`);
    return;
  }
  writeFileSync(join(outDir, "wasm-metrics.json"), JSON.stringify(wasmMetrics, null, 2) + "\n");
  for (const name of ["FMFAPC", "MFAPC", "MFAC"]) {
    if (!wasmMetrics[name] || typeof wasmMetrics[name].std_x !== "number") {
      fail(`the wasm metrics have no ${name}.std_x: ${result.metrics.slice(0, 200)}`);
    }
  }

  if (args.nativeConfig) {
    const mismatches = [];
    const n = compare(JSON.parse(readFileSync(args.nativeConfig, "utf8")), JSON.parse(result.config), "config", mismatches);
    if (mismatches.length) fail(`preset_config("comb") differs from ${args.nativeConfig}:\n    ${mismatches.join("\n    ")}`);
    else ok(`preset_config("comb") equals the native \`auvlab config --preset comb\` (${n} numbers)`);
  }

  if (!args.nativeMetrics) {
    console.log("NOTICE: no --native-metrics file (or $AUVLAB_NATIVE_METRICS): skipping the native cross-check");
    return;
  }
  const native = JSON.parse(readFileSync(args.nativeMetrics, "utf8"));
  const mismatches = [];
  const n = compare(native, wasmMetrics, "", mismatches);
  if (mismatches.length) {
    fail(`wasm and native metrics differ (tolerance ${TOLERANCE}):\n    ${mismatches.join("\n    ")}`);
  } else if (n === 0) {
    fail("the metrics contain no numbers to compare");
  } else {
    ok(`wasm metrics equal the native CLI's: ${n} numbers over ${Object.keys(native).length} controllers, within ${TOLERANCE}`);
  }
}

// The File menu and its "Export results (CSV)…" item, in CSS pixels of the 1280×800 window
// (egui draws into a canvas, so there is no DOM to click; see tests/browser/out/page.png).
const FILE_MENU = { x: 123, y: 12 };
const EXPORT_CSV_ITEM = { x: 182, y: 85 };

async function csvDownload(page) {
  try {
    await page.mouse.click(FILE_MENU.x, FILE_MENU.y);
    // A loaded machine needs more than half a second to paint the open menu (seen in CI-like
    // runs at 38 ms per simulation); the screenshot shows what the next click will hit.
    await page.waitForTimeout(1500);
    await page.screenshot({ path: join(outDir, "file-menu.png") });
    const [download] = await Promise.all([
      page.waitForEvent("download", { timeout: 15000 }),
      page.mouse.click(EXPORT_CSV_ITEM.x, EXPORT_CSV_ITEM.y),
    ]);
    const name = download.suggestedFilename();
    const path = await download.path();
    // The table's header is the first line after the # lines of the config and metrics.
    const lines = readFileSync(path, "utf8").split("\n");
    const firstLine = lines.find((l) => !l.startsWith("#")) ?? "";
    const described = lines[0].startsWith("# auvlab ") && lines.some((l) => l.startsWith("# config,"));
    if (name !== "auvlab-results.csv") {
      fail(`the CSV export downloaded ${JSON.stringify(name)}, not auvlab-results.csv`);
    } else if (!firstLine.startsWith("controller,t_s,x_m,y_m,psi_rad")) {
      fail(`the downloaded CSV's table starts with ${JSON.stringify(firstLine.slice(0, 80))}`);
    } else if (!described) {
      fail(`the downloaded CSV does not open with its config: ${JSON.stringify(lines[0].slice(0, 80))}`);
    } else {
      ok(`File → Export results (CSV) downloaded ${name} at the first click (${firstLine.split(",").length} columns)`);
    }
    await page.screenshot({ path: join(outDir, "after-export.png") });
  } catch (e) {
    await page.screenshot({ path: join(outDir, "export-failed.png") }).catch(() => {});
    fail(`File → Export results (CSV) gave no download: ${e.message} (see ${join(outDir, "export-failed.png")})`);
  }
}

async function badInput(page) {
  const r = await page.evaluate(() => {
    try {
      const v = window.wasmBindings.simulate("{");
      return { threw: false, value: String(v).slice(0, 200) };
    } catch (e) {
      return {
        threw: true,
        isError: e instanceof Error,
        type: typeof e,
        message: e instanceof Error ? e.message : String(e),
      };
    }
  });
  if (!r.threw) {
    fail(`simulate("{") returned instead of throwing: ${r.value}`);
  } else if (!r.isError) {
    fail(`simulate("{") threw a ${r.type}, not an Error: ${JSON.stringify(r.message)}`);
  } else if (!/config/i.test(r.message)) {
    fail(`simulate("{") threw an Error that does not mention the config: ${JSON.stringify(r.message)}`);
  } else {
    ok(`simulate("{") throws Error(${JSON.stringify(r.message)})`);
  }
  // The page survives: the bindings still answer and the UI keeps drawing frames.
  try {
    const alive = await withTimeout(
      page.evaluate(async () => {
        const cfg = JSON.parse(window.wasmBindings.preset_config("hexagon"));
        const frames = await new Promise((res) => {
          let n = 0;
          const tick = () => (++n >= 3 ? res(n) : requestAnimationFrame(tick));
          requestAnimationFrame(tick);
        });
        return { hasConfig: typeof cfg === "object" && cfg !== null, frames };
      }),
      10000,
      "the liveness check",
    );
    if (alive.hasConfig) ok("the page is alive after the bad input");
    else fail("preset_config(\"hexagon\") did not return a config after the bad input");
  } catch (e) {
    fail(`the page is not alive after simulate("{"): ${e.message}`);
  }
}

// ---------------------------------------------------------------------------------------------
// Screenshot analysis: decode the PNG in a blank page of the same browser (no PNG decoder
// needed in Node) and count the colours.

function rgbKey([r, g, b]) {
  return (r << 16) | (g << 8) | b;
}

async function pixelStats(context, png) {
  const scratch = await context.newPage();
  try {
    return await scratch.evaluate(async (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const bitmap = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
      const c = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = c.getContext("2d");
      ctx.drawImage(bitmap, 0, 0);
      const data = ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
      const counts = {};
      for (let i = 0; i < data.length; i += 4) {
        const key = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
        counts[key] = (counts[key] ?? 0) + 1;
      }
      const pixels = data.length / 4;
      const values = Object.values(counts);
      return {
        width: bitmap.width,
        height: bitmap.height,
        pixels,
        colours: values.length,
        topShare: Math.max(...values) / pixels,
        counts,
      };
    }, png.toString("base64"));
  } finally {
    await scratch.close();
  }
}

main().catch((e) => {
  console.error(`smoke.mjs: ${e.stack ?? e}`);
  process.exit(1);
});
