//! Parameter editors: a slider for exploring plus an exact number entry, with unit and a
//! tooltip that names the paper's equation. Everything a row shows (label, unit, ranges,
//! scale, help, scenario 1's value) comes from the parameter table, [`crate::core::params`].

use egui::Ui;

use crate::core::config::Config;
use crate::core::params::{self, ParamSpec, Scale};

/// The row of the config number at `path` in a 3-column `egui::Grid`: label, slider, exact
/// entry. Returns true when the value changed. A path that is absent from the config (an
/// optional section that is off) draws nothing.
pub fn param_ui(ui: &mut Ui, cfg: &mut Config, path: &str) -> bool {
    let spec = params::spec(path);
    let Some(mut v) = spec.get(cfg) else {
        return false;
    };
    if row_ui(ui, spec, cfg, &mut v) {
        spec.set(cfg, v);
        true
    } else {
        false
    }
}

/// Draws `spec`'s row for value `v` (ranges as they hold in `cfg`) and returns whether the
/// user changed it; the new value is finite and inside the entry range.
fn row_ui(ui: &mut Ui, spec: &ParamSpec, cfg: &Config, v: &mut f64) -> bool {
    let help = spec.hover_text(cfg);
    let label = ui.label(spec.label).on_hover_text(&help);
    let (lo, hi) = spec.entry_range_in(cfg);
    let (s_lo, s_hi) = spec.slider_in(cfg).unwrap_or((lo, hi));
    let mut x = *v;
    let mut changed = false;
    if spec.integer {
        let mut n = x.round().max(0.0) as usize;
        let range = (s_lo.round() as usize)..=(s_hi.round() as usize);
        changed |= ui
            .add(egui::Slider::new(&mut n, range).show_value(false))
            .labelled_by(label.id)
            .on_hover_text(&help)
            .changed();
        changed |= ui
            .add(
                egui::DragValue::new(&mut n)
                    .range((lo as usize)..=(hi as usize))
                    .speed(0.05),
            )
            .labelled_by(label.id)
            .on_hover_text(&help)
            .changed();
        x = n as f64;
    } else {
        let log = spec.slider.is_some_and(|s| s.scale == Scale::Log);
        let slider = egui::Slider::new(&mut x, s_lo..=s_hi)
            .logarithmic(log)
            .show_value(false)
            .clamping(egui::SliderClamping::Never);
        changed |= ui
            .add(slider)
            .labelled_by(label.id)
            .on_hover_text(&help)
            .changed();
        let speed = ((s_hi - s_lo) / 300.0).max(1e-6);
        let unit = if spec.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", spec.unit)
        };
        changed |= ui
            .add(
                egui::DragValue::new(&mut x)
                    .range(lo..=hi)
                    .speed(speed)
                    .max_decimals(spec.decimals.max(1))
                    .suffix(unit),
            )
            .labelled_by(label.id)
            .on_hover_text(&help)
            .changed();
    }
    ui.end_row();
    if changed && x.is_finite() {
        *v = x.clamp(lo, hi);
        return true;
    }
    false
}
