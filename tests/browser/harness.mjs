// What the browser tests share: a static file server for a built dist/, the Chromium binary
// and its flags, and the number-by-number comparison of JSON values (native against wasm).

import { spawnSync } from "node:child_process";
import { existsSync, readFileSync, statSync } from "node:fs";
import { createServer } from "node:http";
import { extname, join, normalize, sep } from "node:path";

/** Numbers agree to this, relative to the larger magnitude (at least 1). */
export const TOLERANCE = 1e-9;

const MIME = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".mjs": "text/javascript; charset=utf-8",
  ".wasm": "application/wasm",
  ".json": "application/json",
  ".css": "text/css; charset=utf-8",
  ".png": "image/png",
  ".svg": "image/svg+xml",
  ".ico": "image/x-icon",
  ".txt": "text/plain; charset=utf-8",
  ".rhai": "text/plain; charset=utf-8",
};

/** Serves the files under `root` on 127.0.0.1 at a free port; resolves to the server. */
export function serve(root) {
  const server = createServer((req, res) => {
    let path;
    try {
      path = decodeURIComponent(new URL(req.url, "http://localhost").pathname);
    } catch {
      res.writeHead(400).end("bad request");
      return;
    }
    if (path.endsWith("/")) path += "index.html";
    const file = normalize(join(root, path));
    if (file !== root && !file.startsWith(root + sep)) {
      res.writeHead(403).end("forbidden");
      return;
    }
    let body;
    try {
      if (!statSync(file).isFile()) throw new Error("not a file");
      body = readFileSync(file);
    } catch {
      res.writeHead(404, { "content-type": "text/plain" }).end("not found");
      return;
    }
    const type = file.endsWith("manifest.json")
      ? "application/manifest+json"
      : MIME[extname(file).toLowerCase()] ?? "application/octet-stream";
    res.writeHead(200, { "content-type": type, "content-length": body.length, "cache-control": "no-store" });
    res.end(req.method === "HEAD" ? undefined : body);
  });
  return new Promise((resolvePromise, reject) => {
    server.once("error", reject);
    server.listen(0, "127.0.0.1", () => resolvePromise(server));
  });
}

/**
 * The real Chromium binary ($CHROMIUM, else Debian's; /usr/bin/chromium is a shell wrapper
 * playwright cannot drive); exits 2 with a message naming `test` when there is none.
 */
export function findChromium(test) {
  const candidates = [];
  if (process.env.CHROMIUM) candidates.push(process.env.CHROMIUM);
  const listed = spawnSync("dpkg", ["-L", "chromium"], { encoding: "utf8" });
  if (listed.status === 0) {
    for (const line of listed.stdout.split("\n")) {
      if (/\/lib\/chromium\/chromium$/.test(line.trim())) candidates.push(line.trim());
    }
  }
  candidates.push("/usr/lib/chromium/chromium");
  const found = candidates.find((c) => existsSync(c));
  if (!found) {
    console.error(`${test}: Chromium not found: install Debian's chromium package (scripts/setup.sh does) or set CHROMIUM`);
    process.exit(2);
  }
  return found;
}

/**
 * Chromium's flags here: root needs --no-sandbox, and this machine's closed network refuses
 * Chromium's background connections (QUIC, component updates, sync).
 */
export const CHROMIUM_ARGS = [
  "--no-sandbox",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
];

/** Whether two numbers agree to TOLERANCE. */
export function close(a, b) {
  return Math.abs(a - b) <= TOLERANCE * Math.max(1, Math.abs(a), Math.abs(b));
}

/** Compares two parsed JSON values; returns the number of numbers compared, records mismatches. */
export function compare(native, wasm, path, mismatches) {
  if (typeof native === "number" && typeof wasm === "number") {
    if (!close(native, wasm)) mismatches.push(`${path}: native ${native}, wasm ${wasm}`);
    return 1;
  }
  if (native === null || wasm === null || typeof native !== "object" || typeof wasm !== "object") {
    if (native !== wasm) mismatches.push(`${path}: native ${JSON.stringify(native)}, wasm ${JSON.stringify(wasm)}`);
    return 0;
  }
  if (Array.isArray(native) !== Array.isArray(wasm)) {
    mismatches.push(`${path}: native and wasm differ in kind (array vs object)`);
    return 0;
  }
  let n = 0;
  const keys = new Set([...Object.keys(native), ...Object.keys(wasm)]);
  for (const k of keys) {
    const p = Array.isArray(native) ? `${path}[${k}]` : path ? `${path}.${k}` : k;
    if (!(k in wasm)) mismatches.push(`${p}: missing in the wasm output`);
    else if (!(k in native)) mismatches.push(`${p}: missing in the native output`);
    else n += compare(native[k], wasm[k], p, mismatches);
  }
  return n;
}
