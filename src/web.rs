//! Browser entry point.

/// Starts the dashboard on the page's canvas.
pub fn start() {
    use wasm_bindgen::JsCast as _;
    wasm_bindgen_futures::spawn_local(async {
        let document = web_sys::window()
            .expect("no window")
            .document()
            .expect("no document");
        let canvas = document
            .get_element_by_id("auvlab_canvas")
            .expect("no canvas")
            .dyn_into::<web_sys::HtmlCanvasElement>()
            .expect("not a canvas");
        let r = eframe::WebRunner::new()
            .start(
                canvas,
                eframe::WebOptions::default(),
                Box::new(|cc| Ok(Box::new(crate::app::AuvLabApp::new(cc)))),
            )
            .await;
        if let Err(e) = r {
            web_sys::console::error_1(&e);
        }
    });
}
