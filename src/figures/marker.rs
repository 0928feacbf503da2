//! Drawing one marker in px: the shapes of [`MarkerShape`], in a panel and as a legend swatch.

use super::elements::MarkerShape;
use crate::text::Text as SvgText;

/// Draws a marker of SVG class `class` centred at `at` (px). `scale` is px per data unit on
/// each axis (y negative, since px grow downwards), used to point [`MarkerShape::Heading`]
/// correctly; `colour` is already escaped.
pub(super) fn write_marker(
    out: &mut SvgText,
    class: &str,
    at: [f64; 2],
    scale: [f64; 2],
    shape: MarkerShape,
    colour: &str,
    filled: bool,
) {
    let fill = if filled { colour } else { "white" };
    let [x, y] = at;
    match shape {
        MarkerShape::Circle => writeln!(
            out,
            r#"<circle class="{class}" cx="{x:.1}" cy="{y:.1}" r="4" fill="{fill}" stroke="{colour}" stroke-width="1.3"/>"#
        ),
        MarkerShape::Square => writeln!(
            out,
            r#"<rect class="{class}" x="{:.1}" y="{:.1}" width="7" height="7" fill="{fill}" stroke="{colour}" stroke-width="1.3"/>"#,
            x - 3.5,
            y - 3.5
        ),
        MarkerShape::Cross => writeln!(
            out,
            r#"<path class="{class}" d="M{:.1} {:.1}L{:.1} {:.1}M{:.1} {:.1}L{:.1} {:.1}" stroke="{colour}" stroke-width="2" fill="none"/>"#,
            x - 4.5,
            y - 4.5,
            x + 4.5,
            y + 4.5,
            x - 4.5,
            y + 4.5,
            x + 4.5,
            y - 4.5
        ),
        MarkerShape::Heading(psi) => {
            let [tip, a, b] = heading_triangle(at, psi, scale);
            writeln!(
                out,
                r#"<path class="{class}" d="M{:.1} {:.1}L{:.1} {:.1}L{:.1} {:.1}Z" fill="{fill}" stroke="{colour}" stroke-width="1.2" stroke-linejoin="round"/>"#,
                tip[0], tip[1], a[0], a[1], b[0], b[1]
            )
        }
    }
}

/// Corners (px) of the pose triangle at `at`: its tip 10 px along the heading `psi` (rad, in
/// data coordinates, turned into px by `scale`), its base 5 px behind, 10 px wide.
fn heading_triangle(at: [f64; 2], psi: f64, scale: [f64; 2]) -> [[f64; 2]; 3] {
    let [x, y] = at;
    let psi = if psi.is_finite() { psi } else { 0.0 };
    let (dx, dy) = (psi.cos() * scale[0], psi.sin() * scale[1]);
    let n = (dx * dx + dy * dy).sqrt();
    let (ux, uy) = if n > 0.0 && n.is_finite() {
        (dx / n, dy / n)
    } else {
        (1.0, 0.0)
    };
    let (vx, vy) = (-uy, ux);
    [
        [x + 10.0 * ux, y + 10.0 * uy],
        [x - 5.0 * ux + 5.0 * vx, y - 5.0 * uy + 5.0 * vy],
        [x - 5.0 * ux - 5.0 * vx, y - 5.0 * uy - 5.0 * vy],
    ]
}
