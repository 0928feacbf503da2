//! What a figure is drawn from, all in data units: [`Panel`]s holding [`Line`]s (with their
//! [`LineStyle`]), [`Marker`]s (with their [`MarkerShape`]) and vertical [`Rule`]s. Plain data:
//! laying them out and writing SVG is `panel.rs`'s and `svg.rs`'s job.

/// How a line is stroked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    /// Continuous.
    Solid,
    /// Long dashes (the reference).
    Dashed,
    /// Short dots.
    Dotted,
}

impl LineStyle {
    /// The SVG `stroke-dasharray` of the style, `None` for a solid line.
    pub(super) fn dasharray(self) -> Option<&'static str> {
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some("7 4"),
            LineStyle::Dotted => Some("1.5 3"),
        }
    }
}

/// One line of a panel: points in data units, drawn in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Legend text; empty to leave it out of the legend.
    pub label: String,
    /// Stroke colour, e.g. `#2ca02c`.
    pub colour: String,
    /// Stroke style.
    pub style: LineStyle,
    /// Stroke width in px.
    pub width: f64,
    /// `[x, y]` in the panel's data units; a non-finite point breaks the line.
    pub points: Vec<[f64; 2]>,
    /// Drawing layer: higher layers are drawn on top, equal layers in order. The legend
    /// lists lines in the order they were added, whatever their layer.
    pub layer: i32,
}

impl Line {
    /// A solid 1.4 px line.
    pub fn new(label: impl Into<String>, colour: impl Into<String>, points: Vec<[f64; 2]>) -> Self {
        Self {
            label: label.into(),
            colour: colour.into(),
            style: LineStyle::Solid,
            width: 1.4,
            points,
            layer: 0,
        }
    }

    /// The same line on another drawing layer.
    pub fn on_layer(mut self, layer: i32) -> Self {
        self.layer = layer;
        self
    }

    /// The same line with another style.
    pub fn styled(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// Shape of a [`Marker`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MarkerShape {
    /// A circle.
    Circle,
    /// A square.
    Square,
    /// A diagonal cross.
    Cross,
    /// A triangle pointing along `heading` (rad, from the x axis towards the y axis, in data
    /// coordinates): a vehicle pose.
    Heading(f64),
}

/// A marker at one data point (not drawn when it falls outside the panel's ranges).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// `[x, y]` in data units (not drawn unless finite).
    pub at: [f64; 2],
    /// Shape.
    pub shape: MarkerShape,
    /// Stroke (and fill) colour.
    pub colour: String,
    /// Filled, or outline only (white inside).
    pub filled: bool,
    /// Legend text (markers with the same text share one legend entry); `None` for none.
    pub legend: Option<String>,
}

/// A vertical line across a panel at one x value, e.g. the time a controller diverged.
#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    /// Position in data units.
    pub x: f64,
    /// Colour.
    pub colour: String,
    /// Short text drawn beside its top end.
    pub label: String,
}

/// One plot: axes, lines, markers, rules.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    /// Title above the plot, e.g. `(b) x position`.
    pub title: String,
    /// Horizontal axis title with unit, e.g. `t (s)`.
    pub x_label: String,
    /// Vertical axis title with unit, e.g. `x (m)`.
    pub y_label: String,
    /// Lines, drawn in order (later on top).
    pub lines: Vec<Line>,
    /// Markers, drawn above the lines.
    pub markers: Vec<Marker>,
    /// Vertical rules, drawn below the lines.
    pub rules: Vec<Rule>,
    /// Fixed x range; `None` fits the data with nice rounded ends.
    pub x_range: Option<[f64; 2]>,
    /// Fixed y range; `None` fits the data with nice rounded ends.
    pub y_range: Option<[f64; 2]>,
    /// One data unit is as long on both axes (for x–y paths).
    pub equal_aspect: bool,
}

impl Panel {
    /// An empty panel with a title and axis titles.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}
