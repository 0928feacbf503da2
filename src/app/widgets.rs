//! Parameter editors: a slider for exploring plus an exact number entry, with unit and a
//! tooltip that names the paper's equation.

use std::ops::RangeInclusive;

use egui::Ui;

/// One real-valued parameter row in a two-column grid: label, slider, exact entry.
/// Returns true when the value changed.
pub struct Param<'a> {
    label: &'a str,
    help: &'a str,
    unit: &'a str,
    slider: RangeInclusive<f64>,
    hard: RangeInclusive<f64>,
    log: bool,
    decimals: usize,
    default: Option<f64>,
}

impl<'a> Param<'a> {
    /// A parameter shown as `label`, explained by `help`, slid over `slider`.
    pub fn new(label: &'a str, help: &'a str, slider: RangeInclusive<f64>) -> Self {
        let hard = slider.clone();
        Self {
            label,
            help,
            unit: "",
            slider,
            hard,
            log: false,
            decimals: 3,
            default: None,
        }
    }

    /// Unit shown after the number.
    pub fn unit(mut self, unit: &'a str) -> Self {
        self.unit = unit;
        self
    }

    /// Range the exact entry accepts (may be wider than the slider's).
    pub fn hard(mut self, hard: RangeInclusive<f64>) -> Self {
        self.hard = hard;
        self
    }

    /// Logarithmic slider.
    pub fn log(mut self) -> Self {
        self.log = true;
        self
    }

    /// The value scenario 1 (Table 2 and the documented defaults) has, for the hover text.
    pub fn default_value(mut self, v: f64) -> Self {
        self.default = Some(v);
        self
    }

    /// Decimals shown.
    pub fn decimals(mut self, d: usize) -> Self {
        self.decimals = d;
        self
    }

    /// Draws the row (call inside a 3-column `egui::Grid`) and returns whether it changed.
    pub fn ui(self, ui: &mut Ui, value: &mut f64) -> bool {
        let mut changed = false;
        // The help, then the range the exact entry accepts, read off the widget itself so
        // that it cannot disagree with it.
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let default = self.default.map_or(String::new(), |d| {
            format!(" Scenario 1's value: {d}{unit}.")
        });
        let help = format!(
            "{}\nAccepts {} to {}{unit}; the slider spans {} to {}.{default}",
            self.help,
            self.hard.start(),
            self.hard.end(),
            self.slider.start(),
            self.slider.end()
        );
        let label = ui.label(self.label).on_hover_text(&help);
        let mut v = *value;
        let slider = egui::Slider::new(&mut v, self.slider.clone())
            .logarithmic(self.log)
            .show_value(false)
            .clamping(egui::SliderClamping::Never);
        if ui
            .add(slider)
            .labelled_by(label.id)
            .on_hover_text(&help)
            .changed()
        {
            changed = true;
        }
        let speed = ((*self.slider.end() - *self.slider.start()) / 300.0).max(1e-6);
        let drag = egui::DragValue::new(&mut v)
            .range(self.hard.clone())
            .speed(speed)
            .max_decimals(self.decimals.max(1))
            .suffix(if self.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", self.unit)
            });
        if ui
            .add(drag)
            .labelled_by(label.id)
            .on_hover_text(&help)
            .changed()
        {
            changed = true;
        }
        ui.end_row();
        if changed && v.is_finite() {
            *value = v.clamp(*self.hard.start(), *self.hard.end());
            return true;
        }
        false
    }
}

/// An integer parameter row (label, slider, exact entry). Returns true when it changed.
pub fn int_param(
    ui: &mut Ui,
    label: &str,
    help: &str,
    value: &mut usize,
    range: RangeInclusive<usize>,
) -> bool {
    let help = format!(
        "{help}\nAn integer from {} to {}.",
        range.start(),
        range.end()
    );
    let help = help.as_str();
    let label = ui.label(label).on_hover_text(help);
    let mut v = *value;
    let mut changed = ui
        .add(egui::Slider::new(&mut v, range.clone()).show_value(false))
        .labelled_by(label.id)
        .on_hover_text(help)
        .changed();
    changed |= ui
        .add(
            egui::DragValue::new(&mut v)
                .range(range.clone())
                .speed(0.05),
        )
        .labelled_by(label.id)
        .on_hover_text(help)
        .changed();
    ui.end_row();
    if changed {
        *value = v.clamp(*range.start(), *range.end());
    }
    changed
}
