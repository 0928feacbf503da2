//! Files in and out: config import (dialog or drag-and-drop), exports (config JSON, results
//! CSV, figures SVG, screenshot PNG) and the shareable link. Dialogs and file reads are the
//! platform's ([`crate::app::platform::Platform`]: threads natively, futures in the
//! browser); their results come back through an [`Inbox`].

use crate::app::platform::{Inbox, IoEvent, Platform};
use crate::app::{state, style, AuvLabApp, Notice};

/// Largest file imported, bytes.
pub const MAX_IMPORT_BYTES: usize = crate::core::config::MAX_CONFIG_BYTES;

/// Why a file's contents cannot be imported.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// Larger than [`MAX_IMPORT_BYTES`].
    #[error("{0} bytes is too large for a config (at most {MAX_IMPORT_BYTES})")]
    TooLarge(u64),
    /// Not UTF-8.
    #[error("it is not a text (UTF-8) file")]
    NotText,
    /// The platform could not read it.
    #[error("{0}")]
    Unreadable(String),
}

/// The text of an imported file's `bytes`, refused if too large or not UTF-8.
pub fn bytes_to_text(bytes: Vec<u8>) -> Result<String, ReadError> {
    if bytes.len() > MAX_IMPORT_BYTES {
        return Err(ReadError::TooLarge(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|_| ReadError::NotText)
}

/// The event for file `name` read as `text`: an import, or a notice of why not.
pub fn read_event(name: String, text: Result<String, ReadError>) -> IoEvent {
    match text {
        Ok(text) => IoEvent::Imported { name, text },
        Err(e) => IoEvent::Notice(Notice::error(format!("Could not read {name}: {e}"))),
    }
}

/// Hands this frame's dropped files to the platform, which queues them as imports.
pub fn handle_drops(ctx: &egui::Context, inbox: &Inbox, platform: &dyn Platform) {
    let dropped = ctx.input(|i| i.raw.dropped_files.clone());
    for f in dropped {
        let name = f.path().file_name().map_or_else(
            || "dropped file".to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        platform.read_dropped(ctx, inbox, f, name);
    }
}

/// Encodes an RGBA screenshot as PNG.
pub fn encode_png(image: &egui::ColorImage) -> Result<Vec<u8>, png::EncodingError> {
    let [w, h] = image.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        let rgba: Vec<u8> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
        writer.write_image_data(&rgba)?;
    }
    Ok(out)
}

/// The app's side of the inbox and the link.
impl AuvLabApp {
    /// Takes this frame's dropped files and finished dialogs.
    pub(super) fn handle_io(&mut self, ctx: &egui::Context) {
        handle_drops(ctx, &self.inbox, &*self.platform);
        for e in self.inbox.drain() {
            match e {
                IoEvent::Imported { name, text } => self.import_config(&name, &text),
                IoEvent::Notice(n) => self.notify(n),
                IoEvent::Screenshot(img) => match encode_png(&img) {
                    Ok(png) => self.save(ctx, "auvlab-screenshot.png", png),
                    Err(e) => self.notify(Notice::error(format!(
                        "Could not encode the screenshot: {e}"
                    ))),
                },
            }
        }
    }

    /// Offers `bytes` for saving as `file_name` (the platform's dialog or download).
    pub(super) fn save(&self, ctx: &egui::Context, file_name: &str, bytes: Vec<u8>) {
        self.platform.save(ctx, &self.inbox, file_name, bytes);
    }

    /// Puts the finished run's config in the app's link, where it has one (that of the
    /// editor may be invalid by now), so that the address bar always opens what is shown.
    pub(super) fn update_link(&mut self, ctx: &egui::Context) {
        if self.platform.link_base().is_none() {
            return;
        }
        let Some(v) = &self.runner.view else {
            return;
        };
        let hash = self.share_fragment(&v.result.config, style::presenting(ctx));
        if hash != self.last_hash {
            self.platform.set_link_fragment(&hash);
            self.last_hash = hash;
        }
    }

    /// The link fragment that opens `cfg` with the pins, the open lesson and the
    /// presentation mode `presenting`: `#cfg=…` (or `#lesson=N` while the lesson's own
    /// scenario is `cfg`), then `&pins=…` and `&present`. The address bar and File → Copy
    /// link both use it, so a copied link restores what the address bar would.
    pub fn share_fragment(&self, cfg: &crate::core::config::Config, presenting: bool) -> String {
        let main = match self.lessons.current() {
            Some(l) if self.lessons.shows_lesson_config(cfg) => format!("#lesson={}", l.id),
            _ => state::config_to_hash(cfg),
        };
        format!(
            "{main}{}{}",
            state::pins_to_hash(&self.state.pins),
            if presenting { "&present" } else { "" }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_encoding_of_a_tiny_image() {
        let img = egui::ColorImage::new([2, 3], vec![egui::Color32::RED; 6]);
        let png = encode_png(&img).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(bytes_to_text(vec![0xff, 0xfe]).is_err());
        assert_eq!(bytes_to_text(b"{}".to_vec()).unwrap(), "{}");
    }
}
