//! Colours and small shared widgets.

use egui::{Color32, RichText, Ui};

use crate::core::config::ControllerKind;

/// Zoom of the presentation mode (View menu, `#present` in a link): larger text and
/// thicker lines for a lecture hall.
pub const PRESENT_ZOOM: f32 = 1.4;

/// Whether the presentation mode is on.
pub fn presenting(ctx: &egui::Context) -> bool {
    ctx.zoom_factor() >= PRESENT_ZOOM - 1e-3
}

/// Switches the presentation mode.
pub fn set_presenting(ctx: &egui::Context, on: bool) {
    ctx.set_zoom_factor(if on { PRESENT_ZOOM } else { 1.0 });
}

/// A plot line's width (points): `base`, and half as much again in presentation mode.
pub fn line_width(ctx: &egui::Context, base: f32) -> f32 {
    if presenting(ctx) {
        1.5 * base
    } else {
        base
    }
}

/// Size of small text (footnotes, legends) in points: egui's 9 is hard to read.
pub const SMALL_TEXT_SIZE: f32 = 11.5;

/// Installs the app's fonts and makes small text readable ([`SMALL_TEXT_SIZE`]): egui's text
/// fonts cut to the scripts the dashboard shows (Ubuntu Light and Hack, Latin and Greek, see
/// `scripts/make-font-subset.sh`; egui's full default fonts are not embedded, which keeps the
/// web build small), egui's five icons, and subsets of DejaVu Sans and Sans Mono as
/// fallbacks, so that labels like Φ̂, ᵀ, ‖·‖, ⊘ and β₁ render.
pub fn install_fonts(ctx: &egui::Context) {
    use egui::{FontData, FontDefinitions, FontFamily, FontTweak};
    use std::sync::Arc;
    ctx.all_styles_mut(|s| {
        if let Some(f) = s.text_styles.get_mut(&egui::TextStyle::Small) {
            f.size = SMALL_TEXT_SIZE;
        }
    });
    let mut fonts = FontDefinitions::empty();
    let data: [(&str, &'static [u8], FontTweak); 5] = [
        (
            "Ubuntu-Light",
            include_bytes!("../../assets/fonts/Ubuntu-Light-subset.ttf"),
            FontTweak::default(),
        ),
        (
            "Hack",
            include_bytes!("../../assets/fonts/Hack-Regular-subset.ttf"),
            FontTweak::default(),
        ),
        (
            "egui-icons",
            include_bytes!("../../assets/fonts/egui-icons.ttf"),
            // As egui sizes them.
            FontTweak {
                scale: 0.90,
                ..Default::default()
            },
        ),
        (
            "dejavu-math",
            include_bytes!("../../assets/fonts/DejaVuSans-math.ttf"),
            FontTweak::default(),
        ),
        (
            "dejavu-mono-math",
            include_bytes!("../../assets/fonts/DejaVuSansMono-math.ttf"),
            FontTweak::default(),
        ),
    ];
    for (name, bytes, tweak) in data {
        fonts.font_data.insert(
            name.to_string(),
            Arc::new(FontData::from_static(bytes).tweak(tweak)),
        );
    }
    let family = |names: &[&str]| names.iter().map(|n| n.to_string()).collect::<Vec<_>>();
    fonts.families.insert(
        FontFamily::Proportional,
        family(&["Ubuntu-Light", "egui-icons", "dejavu-math"]),
    );
    fonts.families.insert(
        FontFamily::Monospace,
        family(&["Hack", "Ubuntu-Light", "egui-icons", "dejavu-mono-math"]),
    );
    ctx.set_fonts(fonts);
}

/// The fixed colour of a controller, used in every plot, table and export.
pub fn controller_colour(kind: ControllerKind) -> Color32 {
    let [r, g, b] = kind.spec().colour;
    Color32::from_rgb(r, g, b)
}

/// Colour of reference curves: the theme's strong text colour.
pub fn reference_colour(ui: &Ui) -> Color32 {
    ui.visuals().strong_text_color()
}

/// A coloured swatch and the controller's name.
pub fn controller_label(ui: &mut Ui, kind: ControllerKind) {
    let size = egui::vec2(12.0, 12.0);
    let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
    ui.painter().rect_filled(rect, 2.0, controller_colour(kind));
    ui.label(kind.name());
}

/// Text in the theme's error colour.
pub fn error_text(ui: &Ui, text: impl Into<String>) -> RichText {
    RichText::new(text.into()).color(ui.visuals().error_fg_color)
}

/// Text in the theme's warning colour.
pub fn warn_text(ui: &Ui, text: impl Into<String>) -> RichText {
    RichText::new(text.into()).color(ui.visuals().warn_fg_color)
}
