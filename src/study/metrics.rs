//! Per-arm measures by generation, as the paper's Fig 18 plots them: the mean and maximum
//! fitness F = c + 2v (SPEC eq 10, summed over participants) and the population similarity
//! simI (eq 5), with a small SVG line chart for the researcher's page.

use super::{arm_err, Study, StudyError};
use serde::Serialize;
use std::fmt::Write;

/// One arm's measures of one generation. F̄ and F_max are `None` for a generation nobody
/// rated yet.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArmMetrics {
    pub arm: String,
    pub generation: usize,
    pub f_mean: Option<f64>,
    pub f_max: Option<f64>,
    pub sim_i: f64,
    /// Participants whose rating of this arm's generation is stored.
    pub ratings: usize,
}

/// Which measure a chart shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    FMean,
    FMax,
    SimI,
}

impl Metric {
    pub fn from_name(name: &str) -> Option<Metric> {
        match name {
            "f_mean" => Some(Metric::FMean),
            "f_max" => Some(Metric::FMax),
            "sim_i" => Some(Metric::SimI),
            _ => None,
        }
    }

    fn title(self) -> &'static str {
        match self {
            Metric::FMean => "mean fitness F̄",
            Metric::FMax => "best fitness F_max",
            Metric::SimI => "population similarity simI",
        }
    }

    fn of(self, m: &ArmMetrics) -> Option<f64> {
        match self {
            Metric::FMean => m.f_mean,
            Metric::FMax => m.f_max,
            Metric::SimI => Some(m.sim_i),
        }
    }
}

impl Study {
    /// Every arm's measures of generations 1 up to the committed one, arm by arm.
    pub fn metrics(&self) -> Result<Vec<ArmMetrics>, StudyError> {
        let last = self.generation()?;
        let mut out = Vec::new();
        for (arm, session) in self.settings.arms.iter().zip(&self.arms) {
            let status = session.status().map_err(arm_err(arm))?;
            for st in status.into_iter().filter(|s| s.generation <= last) {
                out.push(ArmMetrics {
                    arm: arm.clone(),
                    generation: st.generation,
                    f_mean: st.f_mean,
                    f_max: st.f_max,
                    sim_i: st.sim_i,
                    ratings: st.ratings.len(),
                });
            }
        }
        Ok(out)
    }
}

/// Colours of the arms' lines, in arm order (colour-blind safe: Okabe–Ito).
const COLOURS: [&str; 3] = ["#0072B2", "#D55E00", "#009E73"];

/// A line chart of `metric` by generation, one line per arm, with a legend.
pub fn chart_svg(metrics: &[ArmMetrics], arms: &[String], metric: Metric) -> String {
    // Text of 12–15 px: the page may show the chart narrower than its 420 px.
    let (w, h, left, right, top, bottom) = (420.0, 240.0, 48.0, 120.0, 32.0, 40.0);
    let gmax = metrics
        .iter()
        .map(|m| m.generation)
        .max()
        .unwrap_or(1)
        .max(2) as f64;
    let vmax = metrics
        .iter()
        .filter_map(|m| metric.of(m))
        .fold(0.0_f64, f64::max);
    let vmax = if metric == Metric::SimI {
        1.0
    } else {
        vmax.max(1.0).ceil()
    };
    let x = |g: f64| left + (g - 1.0) / (gmax - 1.0) * (w - left - right);
    let y = |v: f64| top + (1.0 - v / vmax) * (h - top - bottom);
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" aria-label="{t} by generation"><rect width="100%" height="100%" fill="#fff"/><text x="{left}" y="20" font-family="sans-serif" font-size="15">{t} by generation</text>"##,
        t = metric.title()
    );
    let _ = write!(
        s,
        r##"<g stroke="#888" stroke-width="1"><line x1="{left}" y1="{y0}" x2="{x1}" y2="{y0}"/><line x1="{left}" y1="{top}" x2="{left}" y2="{y0}"/></g>"##,
        y0 = h - bottom,
        x1 = w - right
    );
    let _ = write!(
        s,
        r##"<g font-family="sans-serif" font-size="12" fill="#333"><text x="{}" y="{}" text-anchor="end">{vmax}</text><text x="{}" y="{}" text-anchor="end">0</text><text x="{left}" y="{}">1</text><text x="{}" y="{}" text-anchor="end">{gmax}</text><text x="{}" y="{}" text-anchor="middle">generation</text></g>"##,
        left - 4.0,
        top + 4.0,
        left - 4.0,
        h - bottom,
        h - bottom + 16.0,
        w - right,
        h - bottom + 16.0,
        (left + w - right) / 2.0,
        h - 6.0
    );
    for (i, arm) in arms.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let points: Vec<String> = metrics
            .iter()
            .filter(|m| &m.arm == arm)
            .filter_map(|m| metric.of(m).map(|v| (m.generation, v)))
            .map(|(g, v)| format!("{:.1},{:.1}", x(g as f64), y(v)))
            .collect();
        if !points.is_empty() {
            let _ = write!(
                s,
                r##"<polyline fill="none" stroke="{colour}" stroke-width="2" points="{}"/>"##,
                points.join(" ")
            );
            for p in &points {
                let (px, py) = p.split_once(',').expect("x,y");
                let _ = write!(
                    s,
                    r##"<circle cx="{px}" cy="{py}" r="3" fill="{colour}"/>"##
                );
            }
        }
        let ly = top + 14.0 + 19.0 * i as f64;
        let _ = write!(
            s,
            r##"<rect x="{}" y="{}" width="12" height="4" fill="{colour}"/><text x="{}" y="{}" font-family="sans-serif" font-size="13">{arm}</text>"##,
            w - right + 10.0,
            ly - 4.0,
            w - right + 26.0,
            ly
        );
    }
    s.push_str("</svg>");
    s
}
