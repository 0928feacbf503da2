// The dashboard's run worker: computes each run the dashboard asks for (a slider drag's, say)
// away from the page's frames. src/web/dashboard.rs embeds this file and starts it from a
// blob: URL as a module worker.
//
// Messages in:
//   {type: "init", glue, module}  as for the batch workers (web/batch-worker.js): the page's
//                                 wasm-bindgen JS and compiled module. Answered by
//                                 {type: "ready"} or {type: "failed", error}.
//   {type: "run", config}         config: a config as JSON text. Answered, in order, by
//                                 {type: "done", meta, data} (the run packed: metrics JSON
//                                 text and a Float64Array of the series, whose buffer is
//                                 transferred, not copied), {type: "done", meta: null} (the
//                                 page computes that run itself), or {type: "done", error}.
//   {type: "spare", data}         an answer's Float64Array, sent back (transferred) once the
//                                 page has read it: the next run's series go into it.

let wasm = null;
let spare = null;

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
  } else if (msg.type === "spare") {
    spare = msg.data;
  } else if (msg.type === "run") {
    try {
      const run = wasm.dashboard_run(msg.config, spare);
      spare = null;
      if (run.data) self.postMessage({ type: "done", meta: run.meta, data: run.data }, [run.data.buffer]);
      else self.postMessage({ type: "done", meta: null });
    } catch (e) {
      self.postMessage({ type: "done", error: String(e?.message ?? e) });
    }
  }
};
