//! The SVG figures (`auvlab::figures`) and the `figures` subcommand: well-formed XML, finite
//! numbers, one line per controller in its colour, axes that cover the data, robustness to
//! diverged, short and non-finite series, and decimation that keeps the peaks.

use std::sync::OnceLock;

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::error::Divergence;
use auvlab::core::sim::{RunResult, Series, Simulation};
use auvlab::core::trajectory::Preset;
use auvlab::figures::{self, decimate, MAX_POINTS};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------
// Helpers: a tiny XML well-formedness checker and attribute scraping.
// ---------------------------------------------------------------------------------------

/// Checks text content or an attribute value: no raw `<`, every `&` starts a known entity.
fn check_text(s: &str) -> Result<(), String> {
    if s.contains('<') {
        return Err(format!("raw '<' in text {s:?}"));
    }
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        rest = &rest[i + 1..];
        let end = rest
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {s:?}"))?;
        let name = &rest[..end];
        let ok = matches!(name, "amp" | "lt" | "gt" | "quot" | "apos")
            || name
                .strip_prefix("#x")
                .is_some_and(|h| !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()))
            || name
                .strip_prefix('#')
                .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
        if !ok {
            return Err(format!("unknown entity &{name}; in {s:?}"));
        }
        rest = &rest[end + 1..];
    }
    Ok(())
}

fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '-' | '_' | ':' | '.')
}

/// A small but strict check of XML well-formedness: an optional declaration, exactly one
/// root element, balanced and properly nested tags, quoted and unique attributes, valid
/// entities, no stray `<` or `&`.
fn check_xml(doc: &str) -> Result<(), String> {
    let mut rest = doc;
    if let Some(r) = rest.strip_prefix("<?xml") {
        let end = r.find("?>").ok_or("unterminated XML declaration")?;
        rest = &r[end + 2..];
    }
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    loop {
        let Some(i) = rest.find('<') else {
            if !stack.is_empty() || !rest.trim().is_empty() {
                return Err(format!("unclosed elements {stack:?} or trailing text"));
            }
            break;
        };
        let text = &rest[..i];
        if stack.is_empty() && !text.trim().is_empty() {
            return Err(format!("text outside the root: {text:?}"));
        }
        check_text(text)?;
        rest = &rest[i + 1..];
        if let Some(r) = rest.strip_prefix("!--") {
            let end = r.find("-->").ok_or("unterminated comment")?;
            rest = &r[end + 3..];
            continue;
        }
        if let Some(r) = rest.strip_prefix('/') {
            let end = r.find('>').ok_or("unterminated end tag")?;
            let name = r[..end].trim();
            match stack.pop() {
                Some(open) if open == name => {}
                other => return Err(format!("</{name}> closes {other:?}")),
            }
            rest = &r[end + 1..];
            continue;
        }
        let name_len = rest
            .find(|c: char| !is_name_char(c))
            .ok_or("unterminated tag")?;
        let name = &rest[..name_len];
        if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit() || c == '-') {
            return Err(format!(
                "bad tag name near {:?}",
                &rest[..rest.len().min(40)]
            ));
        }
        if stack.is_empty() {
            roots += 1;
        }
        rest = &rest[name_len..];
        let mut attrs: Vec<&str> = Vec::new();
        loop {
            let t = rest.trim_start();
            if t.len() == rest.len() && !t.starts_with('>') && !t.starts_with("/>") {
                return Err(format!("<{name}>: attributes must be separated by space"));
            }
            rest = t;
            if let Some(r) = rest.strip_prefix("/>") {
                rest = r;
                break;
            }
            if let Some(r) = rest.strip_prefix('>') {
                stack.push(name.to_string());
                rest = r;
                break;
            }
            let eq = rest
                .find('=')
                .ok_or_else(|| format!("<{name}>: attribute without ="))?;
            let attr = rest[..eq].trim();
            if attr.is_empty() || !attr.chars().all(is_name_char) {
                return Err(format!("<{name}>: bad attribute name {attr:?}"));
            }
            if attrs.contains(&attr) {
                return Err(format!("<{name}>: attribute {attr} twice"));
            }
            attrs.push(attr);
            let r = rest[eq + 1..].trim_start();
            let quote = r
                .chars()
                .next()
                .filter(|c| *c == '"' || *c == '\'')
                .ok_or_else(|| format!("<{name}>: unquoted {attr}"))?;
            let r = &r[1..];
            let end = r
                .find(quote)
                .ok_or_else(|| format!("<{name}>: unterminated {attr}"))?;
            check_text(&r[..end])?;
            rest = &r[end + 1..];
        }
    }
    if roots != 1 {
        return Err(format!("{roots} root elements"));
    }
    Ok(())
}

/// The start tags `<tag ...>` (or `/>`) in `doc`, without the brackets.
fn elements<'a>(doc: &'a str, tag: &str) -> Vec<&'a str> {
    let open = format!("<{tag} ");
    doc.match_indices(&open)
        .map(|(i, _)| {
            let s = &doc[i + 1..];
            &s[..s.find('>').unwrap()]
        })
        .collect()
}

fn attr<'a>(el: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let i = el.find(&key)? + key.len();
    let s = &el[i..];
    Some(&s[..s.find('"')?])
}

/// Text contents of `<text class="{class}" ...>...</text>`, with their x and y.
fn texts(doc: &str, class: &str) -> Vec<(f64, f64, String)> {
    let open = format!("<text class=\"{class}\"");
    doc.match_indices(&open)
        .map(|(i, _)| {
            let s = &doc[i..];
            let gt = s.find('>').unwrap();
            let el = &s[..gt];
            let body = &s[gt + 1..s.find("</text>").unwrap()];
            let num = |n| attr(el, n).unwrap().parse::<f64>().unwrap();
            (num("x"), num("y"), body.to_string())
        })
        .collect()
}

/// Tick label values (typographic minus accepted).
fn tick_values(doc: &str, class: &str) -> Vec<f64> {
    texts(doc, class)
        .into_iter()
        .map(|(_, _, t)| {
            t.replace('−', "-")
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("tick label {t:?}: {e}"))
        })
        .collect()
}

/// Every number in geometry attributes and path data is finite and plausible.
fn check_numbers(doc: &str) -> Result<(), String> {
    for tag in ["line", "rect", "circle", "text", "path", "svg"] {
        for el in elements(doc, tag) {
            for a in [
                "x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "width", "height",
            ] {
                if let Some(v) = attr(el, a) {
                    let v: f64 = v.parse().map_err(|e| format!("<{tag} {a}={v:?}>: {e}"))?;
                    if !v.is_finite() || v.abs() > 1e6 {
                        return Err(format!("<{tag} {a}={v}>"));
                    }
                }
            }
        }
    }
    for el in elements(doc, "path") {
        let d = attr(el, "d").ok_or("path without d")?;
        if d.is_empty() || !d.starts_with('M') {
            return Err(format!("path data {d:?}"));
        }
        for tok in d
            .split(|c: char| c.is_ascii_alphabetic() || c == ' ')
            .filter(|t| !t.is_empty())
        {
            let v: f64 = tok
                .parse()
                .map_err(|e| format!("path number {tok:?}: {e}"))?;
            if !v.is_finite() || v.abs() > 1e6 {
                return Err(format!("path number {v}"));
            }
        }
        if let Some(bad) = d
            .chars()
            .find(|c| !(c.is_ascii_digit() || " .-MLZh".contains(*c)))
        {
            return Err(format!("unexpected {bad:?} in path data"));
        }
    }
    Ok(())
}

fn check_svg(name: &str, svg: &str) {
    assert!(svg.starts_with("<?xml"), "{name}: no XML declaration");
    assert!(
        svg.contains("<svg xmlns=\"http://www.w3.org/2000/svg\""),
        "{name}"
    );
    if let Err(e) = check_xml(svg) {
        panic!("{name}: not well-formed: {e}");
    }
    if let Err(e) = check_numbers(svg) {
        panic!("{name}: bad number: {e}");
    }
}

/// The panels of a figure, each as its own text.
fn panels(svg: &str) -> Vec<&str> {
    svg.split("<g class=\"panel\">").skip(1).collect()
}

/// Series paths of a panel: (label, stroke, dashed, d).
fn series(panel: &str) -> Vec<(String, String, bool, String)> {
    elements(panel, "path")
        .into_iter()
        .filter(|el| attr(el, "class") == Some("series"))
        .map(|el| {
            (
                attr(el, "data-label").unwrap().to_string(),
                attr(el, "stroke").unwrap().to_string(),
                attr(el, "stroke-dasharray").is_some(),
                attr(el, "d").unwrap().to_string(),
            )
        })
        .collect()
}

fn run(preset: Preset) -> RunResult {
    Simulation::new(&Config::preset(preset)).unwrap().run()
}

fn presets() -> &'static [(Preset, RunResult); 2] {
    static RUNS: OnceLock<[(Preset, RunResult); 2]> = OnceLock::new();
    RUNS.get_or_init(|| {
        [
            (Preset::Comb, run(Preset::Comb)),
            (Preset::Hexagon, run(Preset::Hexagon)),
        ]
    })
}

const COLOURS: [(ControllerKind, &str); 3] = [
    (ControllerKind::Fmfapc, "#2ca02c"),
    (ControllerKind::Mfapc, "#1f77b4"),
    (ControllerKind::Mfac, "#d62728"),
];

// ---------------------------------------------------------------------------------------
// The paper's scenarios.
// ---------------------------------------------------------------------------------------

#[test]
fn every_figure_of_both_presets_is_well_formed_xml_with_finite_numbers() {
    for (preset, r) in presets() {
        let set = figures::figure_set(r);
        let names: Vec<&str> = set.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "paths.svg",
                "outputs.svg",
                "inputs.svg",
                "pjm.svg",
                "errors.svg"
            ]
        );
        for (name, svg) in &set {
            check_svg(&format!("{preset:?}/{name}"), svg);
            // Decimation keeps the files small (a 420 s run has 4201 samples per line).
            assert!(
                svg.len() < 400_000,
                "{preset:?}/{name}: {} bytes",
                svg.len()
            );
        }
    }
}

#[test]
fn the_checker_rejects_broken_xml() {
    assert!(check_xml("<svg><g></svg>").is_err());
    assert!(check_xml("<svg a=\"1\" a=\"2\"/>").is_err());
    assert!(check_xml("<svg><text>a & b</text></svg>").is_err());
    assert!(check_xml("<svg/><svg/>").is_err());
    assert!(check_xml("<svg x=1/>").is_err());
    assert!(check_xml("<?xml version=\"1.0\"?>\n<svg><t a=\"&lt;\">&amp;</t></svg>\n").is_ok());
    assert!(check_numbers("<svg><path d=\"M1 2LNaN 3\"/></svg>").is_err());
}

#[test]
fn each_panel_has_one_line_per_controller_in_its_colour_and_a_dashed_reference() {
    let (_, r) = &presets()[0];
    // (figure, panels, has a reference line)
    let expect = [
        (figures::paths_svg(r), 1, true),
        (figures::outputs_svg(r), 3, true),
        (figures::inputs_svg(r), 3, false),
        (figures::pjm_svg(r), 9, false),
        (figures::errors_svg(r), 3, false),
    ];
    for (i, (svg, n_panels, with_ref)) in expect.iter().enumerate() {
        let ps = panels(svg);
        assert_eq!(ps.len(), *n_panels, "figure {i}");
        for p in ps {
            let lines = series(p);
            for (kind, colour) in COLOURS {
                let mine: Vec<_> = lines.iter().filter(|l| l.0 == kind.name()).collect();
                assert_eq!(mine.len(), 1, "figure {i}: {kind} lines");
                assert_eq!(mine[0].1, colour, "figure {i}: {kind} colour");
                assert!(!mine[0].2, "{kind} must be solid");
                assert!(
                    mine[0].3.matches('L').count() > 100,
                    "{kind}: too few points"
                );
                assert_eq!(figures::controller_colour(kind), colour);
            }
            let refs: Vec<_> = lines.iter().filter(|l| l.0 == "reference").collect();
            if *with_ref {
                assert_eq!(refs.len(), 1, "figure {i}: reference");
                assert_eq!(refs[0].1, "#000000");
                assert!(refs[0].2, "the reference is dashed");
            } else {
                assert!(refs.is_empty(), "figure {i}");
            }
        }
        // One legend, naming every controller once.
        let legend = &svg[svg.find("class=\"legend\"").unwrap()..];
        let legend = &legend[..legend.find("</g>").unwrap()];
        for (kind, _) in COLOURS {
            assert_eq!(legend.matches(&format!(">{}<", kind.name())).count(), 1);
        }
    }
}

#[test]
fn path_axes_cover_the_waypoints_and_every_vehicle() {
    for (preset, r) in presets() {
        let svg = figures::paths_svg(r);
        let xs = tick_values(&svg, "xtick");
        let ys = tick_values(&svg, "ytick");
        let (x_hi, y_hi) = match preset {
            Preset::Comb => (60.0, 60.0),
            Preset::Hexagon => (100.0, 120.0),
        };
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert!(
            min(&xs) <= 0.0 && max(&xs) >= x_hi,
            "{preset:?}: x ticks {xs:?}"
        );
        assert!(
            min(&ys) <= 0.0 && max(&ys) >= y_hi,
            "{preset:?}: y ticks {ys:?}"
        );
        // The frame (ticks' pixel span) contains every vehicle position: check through the
        // tick positions' linear map that the data extremes land inside the plot rectangle.
        let frame = elements(&svg, "rect")
            .into_iter()
            .find(|el| attr(el, "fill") == Some("none"))
            .unwrap();
        let f = |n| attr(frame, n).unwrap().parse::<f64>().unwrap();
        let (fx, fy, fw, fh) = (f("x"), f("y"), f("width"), f("height"));
        let xt = texts(&svg, "xtick");
        let yt = texts(&svg, "ytick");
        let val = |s: &str| s.replace('−', "-").parse::<f64>().unwrap();
        let (x0, x1) = (&xt[0], &xt[xt.len() - 1]);
        let (y0, y1) = (&yt[0], &yt[yt.len() - 1]);
        let px_x = |v: f64| x0.0 + (v - val(&x0.2)) / (val(&x1.2) - val(&x0.2)) * (x1.0 - x0.0);
        // y tick labels sit 4 px below their tick.
        let px_y =
            |v: f64| (y0.1 - 4.0) + (v - val(&y0.2)) / (val(&y1.2) - val(&y0.2)) * (y1.1 - y0.1);
        for lane in &r.lanes {
            for e in &lane.series.eta {
                let (px, py) = (px_x(e[0]), px_y(e[1]));
                assert!(
                    px >= fx - 0.5 && px <= fx + fw + 0.5,
                    "{preset:?}: x {}",
                    e[0]
                );
                assert!(
                    py >= fy - 0.5 && py <= fy + fh + 0.5,
                    "{preset:?}: y {}",
                    e[1]
                );
            }
        }
        // Equal aspect: as many px per metre on both axes.
        let sx = (x1.0 - x0.0) / (val(&x1.2) - val(&x0.2));
        let sy = (y0.1 - y1.1) / (val(&y1.2) - val(&y0.2));
        assert!((sx - sy).abs() < 1e-3 * sx, "{preset:?}: {sx} vs {sy} px/m");
        // Waypoints and final poses are marked.
        let markers = elements(&svg, "rect")
            .into_iter()
            .chain(elements(&svg, "path"))
            .filter(|el| attr(el, "class") == Some("marker"))
            .count();
        assert_eq!(
            markers,
            r.config.trajectory.waypoints.len() + 3,
            "{preset:?}"
        );
    }
}

#[test]
fn time_plots_span_the_run_and_yaw_is_in_degrees() {
    let (_, r) = &presets()[0];
    for svg in [
        figures::outputs_svg(r),
        figures::inputs_svg(r),
        figures::errors_svg(r),
        figures::pjm_svg(r),
    ] {
        for p in panels(&svg) {
            let t = tick_values(p, "xtick");
            assert_eq!(t.first(), Some(&0.0), "{t:?}");
            assert!(
                *t.last().unwrap() >= 400.0 && *t.last().unwrap() <= 420.0,
                "{t:?}"
            );
            assert!(p.contains(">t (s)</text>"));
        }
    }
    let outputs = figures::outputs_svg(r);
    let ps = panels(&outputs);
    assert!(ps[0].contains(">x (m)</text>") && ps[1].contains(">y (m)</text>"));
    assert!(ps[2].contains(">ψ (°)</text>"));
    // The comb's path heading reaches 180°: in radians the ticks would stop near 3.
    let yaw_ticks = tick_values(ps[2], "ytick");
    assert!(
        yaw_ticks.iter().any(|&v| v >= 150.0),
        "yaw ticks {yaw_ticks:?}"
    );
    let inputs = figures::inputs_svg(r);
    for unit in ["F_u (N)", "F_v (N)", "M_r (N·m)"] {
        assert!(inputs.contains(&format!(">{unit}</text>")), "{unit}");
    }
    // Input ticks cover the recorded commands.
    let ps = panels(&inputs);
    for (i, p) in ps.iter().enumerate() {
        let ticks = tick_values(p, "ytick");
        let step = ticks[1] - ticks[0];
        let lane = &r.lanes[0].series.tau;
        let (lo, hi) = lane
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v[i]), b.max(v[i]))
            });
        assert!(ticks[0] <= lo + step && *ticks.last().unwrap() >= hi - step);
    }
}

// ---------------------------------------------------------------------------------------
// Robustness.
// ---------------------------------------------------------------------------------------

fn truncate(s: &mut Series, n: usize) {
    s.t.truncate(n);
    s.eta.truncate(n);
    s.nu.truncate(n);
    s.reference.truncate(n);
    s.nu_ref.truncate(n);
    s.tau.truncate(n);
    s.phi.truncate(n);
    s.phi_pred.truncate(n);
    s.f_d.truncate(n);
    s.believed.truncate(n);
    s.measured.truncate(n);
    s.error.truncate(n);
    s.resets.truncate(n);
    s.weights.truncate(n);
}

#[test]
fn diverged_short_and_nan_series_do_not_break_the_figures() {
    let mut cfg = Config::preset(Preset::Comb);
    cfg.simulation.duration = Some(60.0);
    let mut r = Simulation::new(&cfg).unwrap().run();
    // MFAC "diverged" after 100 samples, ending in NaN.
    let mfac = r
        .lanes
        .iter_mut()
        .find(|l| l.controller == ControllerKind::Mfac)
        .unwrap();
    truncate(&mut mfac.series, 100);
    mfac.series.eta[99] = [f64::NAN, f64::INFINITY, f64::NAN];
    mfac.series.tau[99] = [f64::NAN; 3];
    mfac.diverged = Some(Divergence {
        time: 9.9,
        quantity: "surge speed u".into(),
        value: f64::NAN,
        bound: "|u| ≤ 5 & <finite>".into(),
    });
    // MFAPC has holes: NaN, ±inf and an absurd value in the middle of every signal.
    let mfapc = r
        .lanes
        .iter_mut()
        .find(|l| l.controller == ControllerKind::Mfapc)
        .unwrap();
    for (k, bad) in [
        (200, f64::NAN),
        (300, f64::INFINITY),
        (301, f64::NEG_INFINITY),
        (400, 1e300),
    ] {
        let s = &mut mfapc.series;
        s.eta[k] = [bad; 3];
        s.tau[k] = [bad; 3];
        s.phi[k] = [bad; 9];
        s.error[k] = [bad; 3];
        s.reference[k] = [bad; 3];
    }
    // FMFAPC recorded a single sample.
    let fmfapc = r
        .lanes
        .iter_mut()
        .find(|l| l.controller == ControllerKind::Fmfapc)
        .unwrap();
    truncate(&mut fmfapc.series, 1);

    for (name, svg) in figures::figure_set(&r) {
        check_svg(&name, &svg);
        assert!(
            svg.contains("MFAC (diverged at t = 9.9 s)"),
            "{name}: no divergence in the legend"
        );
        assert!(
            svg.contains("&lt;finite&gt;"),
            "{name}: reason not escaped/shown"
        );
        for p in panels(&svg) {
            let lines = series(p);
            let mfapc = lines.iter().find(|l| l.0 == "MFAPC").unwrap();
            // Three holes (300 and 301 are adjacent): the line restarts after each.
            assert!(
                mfapc.3.matches('M').count() >= 4,
                "{name}: {}",
                &mfapc.3[..80]
            );
            let fmfapc = lines.iter().find(|l| l.0 == "FMFAPC").unwrap();
            assert!(fmfapc.3.ends_with("h0"), "{name}: one sample is a dot");
            if name != "paths.svg" {
                // The divergence instant is marked in every time plot.
                let rule = elements(p, "line")
                    .into_iter()
                    .find(|el| attr(el, "class") == Some("rule"))
                    .unwrap_or_else(|| panic!("{name}: no divergence rule"));
                assert_eq!(attr(rule, "stroke"), Some("#d62728"));
            }
        }
    }
    // The axis range ignores the absurd 1e300 and still covers the data.
    let svg = figures::outputs_svg(&r);
    let ticks = tick_values(panels(&svg)[0], "ytick");
    assert!(*ticks.last().unwrap() < 1000.0, "{ticks:?}");
}

#[test]
fn a_run_without_samples_or_controllers_still_gives_valid_figures() {
    let mut r = presets()[1].1.clone();
    for l in &mut r.lanes {
        truncate(&mut l.series, 0);
    }
    for (name, svg) in figures::figure_set(&r) {
        check_svg(&format!("empty/{name}"), &svg);
    }
    r.lanes.clear();
    for (name, svg) in figures::figure_set(&r) {
        check_svg(&format!("no lanes/{name}"), &svg);
        assert!(series(&svg).iter().all(|l| l.0 == "reference"));
    }
}

#[test]
fn text_from_the_config_is_escaped() {
    let mut r = presets()[0].1.clone();
    r.config.name = "a <b> & \"c\" 'd' \u{1}".into();
    for (name, svg) in figures::figure_set(&r) {
        check_svg(&name, &svg);
        assert!(
            svg.contains("a &lt;b&gt; &amp; &quot;c&quot; &apos;d&apos;"),
            "{name}"
        );
    }
    assert_eq!(figures::escape_xml("<&>\"'"), "&lt;&amp;&gt;&quot;&apos;");
}

// ---------------------------------------------------------------------------------------
// Decimation.
// ---------------------------------------------------------------------------------------

fn extremes(points: &[[f64; 2]], coord: usize) -> (f64, f64) {
    points
        .iter()
        .filter(|p| p[coord].is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p[coord]), b.max(p[coord]))
        })
}

#[test]
fn decimation_keeps_global_extremes_of_a_spiky_series() {
    // A smooth signal with single-sample spikes, up and down, between bucket boundaries.
    let n = 100_000;
    let mut pts: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let t = i as f64 * 0.01;
            [t, (t * 0.3).sin()]
        })
        .collect();
    pts[12_345][1] = 50.0;
    pts[77_777][1] = -40.0;
    pts[50_001][1] = 7.0;
    let d = decimate(&pts, MAX_POINTS);
    assert!(d.len() <= MAX_POINTS, "{} points", d.len());
    // MAX_POINTS / 4 buckets of at least a first and a last point each.
    assert!(d.len() >= MAX_POINTS / 2, "{} points: too thin", d.len());
    assert_eq!(extremes(&d, 1), (-40.0, 50.0));
    assert!(d.contains(&pts[50_001]), "a local spike survives too");
    assert_eq!(d.first(), pts.first());
    assert_eq!(d.last(), pts.last());
    // Order is preserved (time increases).
    assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
    // Short series are not touched.
    assert_eq!(decimate(&pts[..1000], MAX_POINTS), pts[..1000].to_vec());
}

#[test]
fn decimation_turns_non_finite_points_into_single_breaks() {
    let nan = f64::NAN;
    let pts = [
        [nan, 0.0],
        [0.0, 1.0],
        [1.0, f64::INFINITY],
        [2.0, nan],
        [3.0, 2.0],
        [4.0, 3.0],
        [5.0, nan],
    ];
    let d = decimate(&pts, 100);
    let shown: Vec<String> = d.iter().map(|p| format!("{:?}", p)).collect();
    assert_eq!(
        shown,
        ["[0.0, 1.0]", "[NaN, NaN]", "[3.0, 2.0]", "[4.0, 3.0]"]
    );
    assert!(decimate(&[], 10).is_empty());
    assert!(decimate(&[[nan, nan]], 10).is_empty());
}

#[test]
fn decimation_of_a_closed_path_keeps_its_extent_in_x_and_y() {
    // An x–y path (x not monotone): a circle with a notch; the bounding box must survive.
    let n = 20_000;
    let mut pts: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            [10.0 * a.cos(), 10.0 * a.sin()]
        })
        .collect();
    pts[4321] = [-30.0, 3.0];
    let d = decimate(&pts, MAX_POINTS);
    assert!(d.len() <= MAX_POINTS);
    assert_eq!(extremes(&d, 0), extremes(&pts, 0));
    assert_eq!(extremes(&d, 1), extremes(&pts, 1));
}

proptest! {
    #[test]
    fn decimation_keeps_extremes_and_bounds_the_size(
        ys in prop::collection::vec(-1e6f64..1e6, 1..5000),
        max in 6usize..2000,
    ) {
        let pts: Vec<[f64; 2]> = ys.iter().enumerate().map(|(i, &y)| [i as f64, y]).collect();
        let d = decimate(&pts, max);
        prop_assert!(d.len() <= max);
        prop_assert_eq!(extremes(&d, 1), extremes(&pts, 1));
        prop_assert_eq!(d.first(), pts.first());
        prop_assert_eq!(d.last(), pts.last());
        prop_assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
    }
}

// ---------------------------------------------------------------------------------------
// The `figures` subcommand.
// ---------------------------------------------------------------------------------------

fn auvlab(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_auvlab"))
        .args(args)
        .output()
        .expect("run auvlab")
}

#[test]
fn the_figures_subcommand_writes_both_scenarios() {
    let dir = std::env::temp_dir().join(format!("auvlab-figures-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = auvlab(&["figures", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let printed: Vec<&str> = stdout.lines().collect();
    assert_eq!(printed.len(), 10, "{stdout}");
    for scenario in ["comb", "hexagon"] {
        for file in ["paths", "outputs", "inputs", "pjm", "errors"] {
            let path = dir.join(scenario).join(format!("{file}.svg"));
            let svg = std::fs::read_to_string(&path).unwrap();
            check_svg(&path.display().to_string(), &svg);
            assert!(
                printed.contains(&path.to_str().unwrap()),
                "{path:?} not printed"
            );
        }
    }
    // The files are exactly the library's figures of the presets.
    let comb = dir.join("comb").join("paths.svg");
    assert_eq!(
        std::fs::read_to_string(&comb).unwrap(),
        figures::paths_svg(&presets()[0].1)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_figures_subcommand_reports_an_unwritable_directory() {
    // A regular file where the directory should go.
    let file = std::env::temp_dir().join(format!("auvlab-figures-file-{}", std::process::id()));
    std::fs::write(&file, "not a directory").unwrap();
    let out = auvlab(&["figures", "--out", file.to_str().unwrap()]);
    std::fs::remove_file(&file).unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.starts_with("error: cannot create directory"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.stdout.is_empty());
}
