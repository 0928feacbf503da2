// Browser test of Theorem 2's observer design in wasm (issue 27): for each config given, the
// page's `wasmBindings.observer_lmi(config)` must give the certificate that the native
// `auvlab stability --config FILE --format json` gives as its `observer_lmi` (gains, P, decay
// rate, every error matrix) to 1e-9 (relative to the larger magnitude, at least 1), and `observer_gains(config)` its
// gains; it times the design alone in the page (median of 7, a benchmark figure printed for
// the README, not a pass/fail).
//
//   node tests/browser/observer_lmi.mjs --dist DIR CONFIG.json NATIVE-STABILITY.json [...]
//
// scripts/test.sh writes the pairs (the presets with `observer.gains` "lmi") in its native CLI
// stage. Exit 1 on any mismatch.

import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve, sep } from "node:path";

import { chromium } from "playwright-core";

import { CHROMIUM_ARGS, TOLERANCE, compare, findChromium, serve } from "./harness.mjs";

function parseArgs(argv) {
  const pairs = [];
  let dist = null;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === "--dist") dist = resolve(argv[++i]);
    else pairs.push(resolve(argv[i]));
  }
  if (!dist || pairs.length === 0 || pairs.length % 2 !== 0) {
    console.error("usage: node tests/browser/observer_lmi.mjs --dist DIR CONFIG.json NATIVE-STABILITY.json [...]");
    process.exit(2);
  }
  return { dist, pairs };
}

const { dist, pairs } = parseArgs(process.argv.slice(2));
const server = await serve(dist);
const userDataDir = mkdtempSync(join(tmpdir(), "auvlab-lmi-"));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: findChromium("observer_lmi.mjs"),
  headless: true,
  args: CHROMIUM_ARGS,
});
const failures = [];
try {
  const page = context.pages()[0] ?? (await context.newPage());
  await page.goto(`http://127.0.0.1:${server.address().port}/`, { waitUntil: "load", timeout: 60000 });
  await page.waitForFunction(() => window.wasmBindings?.observer_lmi, null, { timeout: 60000 });
  for (let i = 0; i < pairs.length; i += 2) {
    const config = readFileSync(pairs[i], "utf8");
    const native = JSON.parse(readFileSync(pairs[i + 1], "utf8")).observer_lmi;
    // The certificate once (it also bisects for the fastest feasible rate), then the design
    // alone seven times for its median.
    const { text, gains, ms, certificateMs } = await page.evaluate((cfg) => {
      let start = performance.now();
      const text = window.wasmBindings.observer_lmi(cfg);
      const certificateMs = performance.now() - start;
      const times = [];
      let gains = null;
      for (let k = 0; k < 7; k++) {
        start = performance.now();
        gains = window.wasmBindings.observer_gains(cfg);
        times.push(performance.now() - start);
      }
      times.sort((x, y) => x - y);
      return { text, gains, ms: times[3], certificateMs };
    }, config);
    const wasm = JSON.parse(text);
    const mismatches = [];
    const n = compare(native, wasm, "observer_lmi", mismatches);
    compare(native.gains, JSON.parse(gains), "observer_gains", mismatches);
    const name = pairs[i].split(sep).pop();
    if (!native.feasible || !wasm.feasible) failures.push(`${name}: not feasible (wasm ${wasm.feasible}, native ${native.feasible})`);
    if (mismatches.length) failures.push(`${name}: wasm differs from native:\n    ${mismatches.slice(0, 20).join("\n    ")}`);
    else console.log(`ok: ${name}: the wasm certificate (${wasm.method}, gains, P, ${wasm.error_matrices.length} error matrices) equals the native one (${n} numbers, to ${TOLERANCE})`);
    console.log(
      `  Theorem 2's observer design in the page (${wasm.method} gains), ${name}: median ${ms.toFixed(1)} ms of 7; ` +
        `the whole certificate with the fastest-rate search ${certificateMs.toFixed(0)} ms`,
    );
  }
} catch (e) {
  failures.push(`the page failed: ${e.message}`);
} finally {
  await context.close().catch(() => {});
  server.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
if (failures.length) {
  console.error(`observer LMI browser test FAILED:\n  - ${failures.join("\n  - ")}`);
  process.exit(1);
}
console.log("observer LMI browser test passed");
