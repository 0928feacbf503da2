// One simulation worker of the dashboard's batch views (sweeps, Monte Carlo studies); the
// pool that starts it is src/web/workers.rs, which embeds this file and starts it from a
// blob: URL as a module worker.
//
// Messages in:
//   {type: "init", glue, module}  glue: URL of the page's wasm-bindgen JS; module: the page's
//                                 compiled WebAssembly.Module (so nothing is fetched or
//                                 compiled twice). Answered by {type: "ready"} or
//                                 {type: "failed", error}.
//   {type: "run", id, config}     config: a config as JSON text. Answered by
//                                 {type: "done", id, metrics} (JSON text of the run's
//                                 metrics) or {type: "done", id, error, fatal} (fatal: the
//                                 wasm instance trapped and is not used again).
// The wasm's entry point sees no window here and starts no dashboard.

let wasm = null;

self.onmessage = async (event) => {
  const msg = event.data;
  if (msg.type === "init") {
    try {
      const glue = await import(msg.glue);
      await glue.default({ module_or_path: msg.module });
      wasm = glue;
      self.postMessage({ type: "ready" });
    } catch (e) {
      self.postMessage({ type: "failed", error: String(e?.message ?? e) });
    }
  } else if (msg.type === "run") {
    try {
      self.postMessage({ type: "done", id: msg.id, metrics: wasm.batch_run(msg.config) });
    } catch (e) {
      const fatal = e instanceof WebAssembly.RuntimeError;
      self.postMessage({ type: "done", id: msg.id, error: String(e?.message ?? e), fatal });
    }
  }
};
