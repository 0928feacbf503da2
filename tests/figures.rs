//! The SVG figures (`auvlab::figures`) and the `figures` subcommand: well-formed XML (parsed
//! by roxmltree), finite
//! numbers, one line per controller in its colour, axes that cover the data, robustness to
//! diverged, short and non-finite series, and decimation that keeps the peaks.

use std::sync::OnceLock;

use auvlab::core::config::{Config, ControllerKind};
use auvlab::core::error::Divergence;
use auvlab::core::sim::{RunResult, Series, Simulation};
use auvlab::core::trajectory::Preset;
use auvlab::figures::{self, decimate, MAX_POINTS};
use proptest::prelude::*;
use roxmltree::{Document, Node};

// ---------------------------------------------------------------------------------------
// Helpers: parsing with roxmltree (a strict XML 1.0 parser) and reading the tree.
// ---------------------------------------------------------------------------------------

const SVG_NS: &str = "http://www.w3.org/2000/svg";

/// The elements named `tag` at or below `node`, in document order.
fn elements<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Vec<Node<'a, 'i>> {
    node.descendants().filter(|n| n.has_tag_name(tag)).collect()
}

/// The elements of SVG class `class` at or below `node`.
fn of_class<'a, 'i>(node: Node<'a, 'i>, class: &str) -> Vec<Node<'a, 'i>> {
    node.descendants()
        .filter(|n| n.attribute("class") == Some(class))
        .collect()
}

/// The text content of an element (its character data, entities decoded).
fn text_of(n: Node) -> String {
    n.descendants()
        .filter(|c| c.is_text())
        .filter_map(|c| c.text())
        .collect()
}

/// Whether a `<text>` element at or below `node` says exactly `s`.
fn has_text(node: Node, s: &str) -> bool {
    elements(node, "text").into_iter().any(|t| text_of(t) == s)
}

/// Text contents of `<text class="{class}" ...>...</text>`, with their x and y.
fn texts(node: Node, class: &str) -> Vec<(f64, f64, String)> {
    of_class(node, class)
        .into_iter()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let num = |a| n.attribute(a).unwrap().parse::<f64>().unwrap();
            (num("x"), num("y"), text_of(n))
        })
        .collect()
}

/// Tick label values (typographic minus accepted).
fn tick_values(node: Node, class: &str) -> Vec<f64> {
    texts(node, class)
        .into_iter()
        .map(|(_, _, t)| {
            t.replace('−', "-")
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("tick label {t:?}: {e}"))
        })
        .collect()
}

/// Every number in geometry attributes and path data is finite and plausible.
fn check_numbers(doc: &Document) -> Result<(), String> {
    for el in doc.descendants().filter(|n| n.is_element()) {
        let tag = el.tag_name().name();
        for a in [
            "x", "y", "x1", "y1", "x2", "y2", "cx", "cy", "r", "width", "height",
        ] {
            if let Some(v) = el.attribute(a) {
                let v: f64 = v.parse().map_err(|e| format!("<{tag} {a}={v:?}>: {e}"))?;
                if !v.is_finite() || v.abs() > 1e6 {
                    return Err(format!("<{tag} {a}={v}>"));
                }
            }
        }
    }
    for el in elements(doc.root(), "path") {
        let d = el.attribute("d").ok_or("path without d")?;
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

/// Parses a figure and checks it: an XML declaration, well-formed XML (roxmltree: one root,
/// balanced and properly nested tags, quoted and unique attributes, known entities, no stray
/// `<` or `&`), an SVG 1.1 root in the SVG namespace with a title, finite numbers.
fn check_svg<'i>(name: &str, svg: &'i str) -> Document<'i> {
    assert!(svg.starts_with("<?xml"), "{name}: no XML declaration");
    let doc = Document::parse(svg).unwrap_or_else(|e| panic!("{name}: not well-formed: {e}"));
    let root = doc.root_element();
    assert!(
        root.has_tag_name((SVG_NS, "svg")),
        "{name}: root {:?}",
        root.tag_name()
    );
    assert_eq!(root.attribute("version"), Some("1.1"), "{name}");
    assert!(
        root.first_element_child()
            .is_some_and(|t| t.has_tag_name("title")),
        "{name}: no title first"
    );
    if let Err(e) = check_numbers(&doc) {
        panic!("{name}: bad number: {e}");
    }
    doc
}

/// The panels of a figure.
fn panels<'a, 'i>(doc: &'a Document<'i>) -> Vec<Node<'a, 'i>> {
    of_class(doc.root(), "panel")
        .into_iter()
        .filter(|n| n.has_tag_name("g"))
        .collect()
}

/// Series paths at or below `node`: (label, stroke, dashed, d).
fn series(node: Node) -> Vec<(String, String, bool, String)> {
    of_class(node, "series")
        .into_iter()
        .filter(|el| el.has_tag_name("path"))
        .map(|el| {
            (
                el.attribute("data-label").unwrap().to_string(),
                el.attribute("stroke").unwrap().to_string(),
                el.attribute("stroke-dasharray").is_some(),
                el.attribute("d").unwrap().to_string(),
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
    let parse = |s| Document::parse(s);
    assert!(parse("<svg><g></svg>").is_err());
    assert!(parse("<svg a=\"1\" a=\"2\"/>").is_err());
    assert!(parse("<svg><text>a & b</text></svg>").is_err());
    assert!(parse("<svg><text>a < b</text></svg>").is_err());
    assert!(parse("<svg><text>&nbsp;</text></svg>").is_err());
    assert!(parse("<svg/><svg/>").is_err());
    assert!(parse("<svg x=1/>").is_err());
    assert!(parse("<?xml version=\"1.0\"?>\n<svg><t a=\"&lt;\">&amp;</t></svg>\n").is_ok());
    let numbers = |d: &str| check_numbers(&Document::parse(d).unwrap());
    assert!(numbers("<svg><path d=\"M1 2LNaN 3\"/></svg>").is_err());
    assert!(numbers("<svg><line x1=\"inf\"/></svg>").is_err());
    assert!(numbers("<svg><path d=\"M1 2L3 4h0\"/></svg>").is_ok());
    // The structure checks fail too.
    let caught = |svg: &'static str| {
        std::panic::catch_unwind(|| {
            check_svg("broken", svg);
        })
        .is_err()
    };
    assert!(caught(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"><title/></svg>"
    ));
    assert!(caught(
        "<?xml version=\"1.0\"?><svg version=\"1.1\"><title/></svg>"
    ));
    assert!(caught("<?xml version=\"1.0\"?><svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"><g/></svg>"));
    assert!(!caught("<?xml version=\"1.0\"?><svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"><title/></svg>"));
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
        let doc = check_svg(&format!("figure {i}"), svg);
        let ps = panels(&doc);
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
        let legends = of_class(doc.root(), "legend");
        assert_eq!(legends.len(), 1, "figure {i}: legends");
        let names: Vec<String> = elements(legends[0], "text")
            .into_iter()
            .map(text_of)
            .collect();
        for (kind, _) in COLOURS {
            assert_eq!(
                names.iter().filter(|n| *n == kind.name()).count(),
                1,
                "figure {i}: {kind} in {names:?}"
            );
        }
    }
}

#[test]
fn path_axes_cover_the_waypoints_and_every_vehicle() {
    for (preset, r) in presets() {
        let svg = figures::paths_svg(r);
        let doc = check_svg("paths", &svg);
        let root = doc.root();
        let xs = tick_values(root, "xtick");
        let ys = tick_values(root, "ytick");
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
        let frame = elements(root, "rect")
            .into_iter()
            .find(|el| el.attribute("fill") == Some("none"))
            .unwrap();
        let f = |n| frame.attribute(n).unwrap().parse::<f64>().unwrap();
        let (fx, fy, fw, fh) = (f("x"), f("y"), f("width"), f("height"));
        let xt = texts(root, "xtick");
        let yt = texts(root, "ytick");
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
        let markers = elements(root, "rect")
            .into_iter()
            .chain(elements(root, "path"))
            .filter(|el| el.attribute("class") == Some("marker"))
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
        let doc = check_svg("time plot", &svg);
        for p in panels(&doc) {
            let t = tick_values(p, "xtick");
            assert_eq!(t.first(), Some(&0.0), "{t:?}");
            assert!(
                *t.last().unwrap() >= 400.0 && *t.last().unwrap() <= 420.0,
                "{t:?}"
            );
            assert!(has_text(p, "t (s)"));
        }
    }
    let outputs = figures::outputs_svg(r);
    let outputs = check_svg("outputs", &outputs);
    let ps = panels(&outputs);
    assert!(has_text(ps[0], "x (m)") && has_text(ps[1], "y (m)"));
    assert!(has_text(ps[2], "ψ (°)"));
    // The comb's path heading reaches 180°: in radians the ticks would stop near 3.
    let yaw_ticks = tick_values(ps[2], "ytick");
    assert!(
        yaw_ticks.iter().any(|&v| v >= 150.0),
        "yaw ticks {yaw_ticks:?}"
    );
    let inputs = figures::inputs_svg(r);
    let inputs = check_svg("inputs", &inputs);
    for unit in ["F_u (N)", "F_v (N)", "M_r (N·m)"] {
        assert!(has_text(inputs.root(), unit), "{unit}");
    }
    // Input ticks cover the recorded commands.
    let ps = panels(&inputs);
    for (i, p) in ps.iter().enumerate() {
        let ticks = tick_values(*p, "ytick");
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
        let doc = check_svg(&name, &svg);
        let legend = of_class(doc.root(), "legend")[0];
        assert!(
            has_text(legend, "MFAC (diverged at t = 9.9 s)"),
            "{name}: no divergence in the legend"
        );
        assert!(svg.contains("&lt;finite&gt;"), "{name}: reason not escaped");
        assert!(
            elements(doc.root(), "text")
                .into_iter()
                .any(|t| text_of(t).ends_with("= NaN (|u| ≤ 5 & <finite>)")),
            "{name}: reason not shown"
        );
        for p in panels(&doc) {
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
                    .find(|el| el.attribute("class") == Some("rule"))
                    .unwrap_or_else(|| panic!("{name}: no divergence rule"));
                assert_eq!(rule.attribute("stroke"), Some("#d62728"));
            }
        }
    }
    // The axis range ignores the absurd 1e300 and still covers the data.
    let svg = figures::outputs_svg(&r);
    let doc = check_svg("outputs", &svg);
    let ticks = tick_values(panels(&doc)[0], "ytick");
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
        let doc = check_svg(&format!("no lanes/{name}"), &svg);
        assert!(series(doc.root()).iter().all(|l| l.0 == "reference"));
    }
}

#[test]
fn text_from_the_config_is_escaped() {
    let mut r = presets()[0].1.clone();
    r.config.name = "a <b> & \"c\" 'd' \u{1}".into();
    for (name, svg) in figures::figure_set(&r) {
        let doc = check_svg(&name, &svg);
        assert!(
            svg.contains("a &lt;b&gt; &amp; &quot;c&quot; &apos;d&apos;"),
            "{name}"
        );
        // It reads back as written, the control character as a space.
        let title = doc.root_element().first_element_child().unwrap();
        assert!(
            text_of(title).starts_with("a <b> & \"c\" 'd'  : "),
            "{name}: {:?}",
            text_of(title)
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
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap(); // a leftover of an earlier run
    }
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
