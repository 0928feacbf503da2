//! SVG figures like the paper's Figures 1–4, drawn from run results (filled in by the figures work).
