//! SVG figures drawn like the paper's: mean F, max F and simI against generation with one
//! line per setting (Fig 12–15), and grouped bars of runs above a simI level (Fig 16/17).

use super::experiment::{ExperimentRuns, SummaryRow, TABLE4_GENERATIONS};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the figure: {0}")]
pub struct PlotError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError(e.to_string())
    }
}

/// Distinct line colours (the usual qualitative set), one per setting.
const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// The three panels of Fig 12–15.
type Panel = (&'static str, fn(&SummaryRow) -> f64);

const PANELS: [Panel; 3] = [
    ("mean F", |r| r.mean_f.mean),
    ("max F", |r| r.max_f.mean),
    ("simI", |r| r.sim_i.mean),
];

/// `NAME.svg`: the three trend panels, means over repetitions against generation.
pub fn trend_figure_svg(runs: &ExperimentRuns) -> Result<String, PlotError> {
    let summary = runs.summary();
    let generations = runs.generations().max(2);
    let reps = runs.runs.first().map_or(0, Vec::len);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1500, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let title = format!(
            "{} ({}): trends under different {}, mean of {reps} runs",
            runs.experiment.name, runs.experiment.figure, runs.experiment.varies
        );
        let root = root.titled(&title, ("sans-serif", 22))?;
        let (legend, root) = root.split_vertically(LEGEND_HEIGHT);
        draw_legend(&legend, runs, LegendMark::Line)?;
        for (area, (metric, value)) in root.split_evenly((1, 3)).iter().zip(PANELS) {
            draw_panel(area, &summary, generations, metric, value)?;
        }
        root.present()?;
    }
    Ok(svg)
}

fn draw_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    summary: &[Vec<SummaryRow>],
    generations: usize,
    metric: &str,
    value: fn(&SummaryRow) -> f64,
) -> Result<(), PlotError> {
    let all = summary.iter().flatten().map(value);
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    let (lo, hi) = if metric == "simI" {
        // Keep the 0.50 and 0.60 reference lines in view.
        (lo.min(0.45), hi.max(0.65))
    } else {
        (lo.min(hi), hi.max(lo))
    };
    let pad = ((hi - lo) * 0.05).max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption(metric, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(62)
        .build_cartesian_2d(1f64..generations as f64, (lo - pad)..(hi + pad))?;
    let decimals = match metric {
        "simI" => 2,
        _ if hi - lo < 10.0 => 1,
        _ => 0,
    };
    chart
        .configure_mesh()
        .x_desc("generation")
        .y_desc(metric)
        .x_label_formatter(&whole)
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .label_style(AXIS_LABELS)
        .axis_desc_style(AXIS_NAMES)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    if metric == "simI" {
        for level in [0.5, 0.6] {
            chart.draw_series(LineSeries::new(
                [(1.0, level), (generations as f64, level)],
                BLACK.mix(0.35).stroke_width(1),
            ))?;
        }
    }
    for (i, rows) in summary.iter().enumerate() {
        let c = color(i);
        chart.draw_series(LineSeries::new(
            rows.iter().map(|r| (r.generation as f64, value(r))),
            c.stroke_width(2),
        ))?;
    }
    Ok(())
}

/// A tick's label on an axis of whole numbers (generations, runs): none between them.
fn whole(v: &f64) -> String {
    match (v - v.round()).abs() < 1e-9 {
        true => format!("{v:.0}"),
        false => String::new(),
    }
}

/// Tick labels and axis names, large enough to read when the figure is scaled to a page.
const AXIS_LABELS: (&str, u32) = ("sans-serif", 14);
const AXIS_NAMES: (&str, u32) = ("sans-serif", 15);

/// Height of the legend strip under a figure's title.
const LEGEND_HEIGHT: u32 = 34;

/// How a legend entry shows its setting: a line (trend panels) or a filled box (bars).
#[derive(Clone, Copy)]
enum LegendMark {
    Line,
    Bar,
}

/// One legend for the whole figure, in a strip of its own above the plots: inside a plot any
/// corner can hide data (bars near the top, lines crossing every corner).
fn draw_legend(
    area: &DrawingArea<SVGBackend, Shift>,
    runs: &ExperimentRuns,
    mark: LegendMark,
) -> Result<(), PlotError> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let font =
        TextStyle::from(("sans-serif", 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let (swatch, gap, spacing) = (22i32, 6i32, 26i32);
    let widths: Vec<i32> = (runs.experiment.settings.iter())
        .map(|s| {
            area.estimate_text_size(&s.label, &font)
                .map(|(w, _)| w as i32)
        })
        .collect::<Result<_, _>>()?;
    let total: i32 = widths.iter().map(|w| swatch + gap + w).sum::<i32>()
        + spacing * (widths.len() as i32 - 1).max(0);
    let (width, height) = area.dim_in_pixel();
    let mut x = ((width as i32 - total) / 2).max(4);
    let y = height as i32 / 2;
    for (i, (setting, w)) in runs.experiment.settings.iter().zip(widths).enumerate() {
        let c = color(i);
        match mark {
            LegendMark::Line => area.draw(&PathElement::new(
                vec![(x, y), (x + swatch, y)],
                c.stroke_width(3),
            ))?,
            LegendMark::Bar => area.draw(&Rectangle::new(
                [(x + 4, y - 7), (x + swatch - 4, y + 7)],
                c.filled(),
            ))?,
        }
        area.draw(&Text::new(
            setting.label.clone(),
            (x + swatch + gap, y),
            font.clone(),
        ))?;
        x += swatch + gap + w + spacing;
    }
    Ok(())
}

/// Fig 16 (`level` 0.50) or Fig 17 (0.60): per Table 4 generation, how many runs of each
/// setting have simI above `level`, as grouped bars.
pub fn runs_above_svg(runs: &ExperimentRuns, level_060: bool) -> Result<String, PlotError> {
    let summary = runs.summary();
    let generations: Vec<usize> = TABLE4_GENERATIONS
        .iter()
        .copied()
        .filter(|&g| g <= runs.generations())
        .collect();
    let reps = runs.runs.first().map_or(0, Vec::len);
    let (level, figure) = if level_060 {
        ("0.60", "Fig 17")
    } else {
        ("0.50", "Fig 16")
    };
    let count = |rows: &[SummaryRow], g: usize| {
        let r = &rows[g - 1];
        if level_060 {
            r.runs_above_060
        } else {
            r.runs_above_050
        }
    };
    let settings = runs.experiment.settings.len().max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        let groups = generations.len().max(1);
        let title = format!("{figure}: runs (of {reps}) with simI > {level}");
        let root = root.titled(&title, ("sans-serif", 22))?;
        let (legend, root) = root.split_vertically(LEGEND_HEIGHT);
        draw_legend(&legend, runs, LegendMark::Bar)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(58)
            .build_cartesian_2d(
                -0.5f64..(groups as f64 - 0.5),
                0f64..(reps.max(1) as f64 * 1.05),
            )?;
        let gens = generations.clone();
        let label = move |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < gens.len() {
                gens[i as usize].to_string()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(groups)
            .x_label_formatter(&label)
            .x_desc("generation")
            .y_desc("runs")
            .y_label_formatter(&whole)
            .label_style(AXIS_LABELS)
            .axis_desc_style(AXIS_NAMES)
            .draw()?;
        let width = 0.8 / settings as f64;
        for (j, rows) in summary.iter().enumerate() {
            let c = color(j);
            chart.draw_series(generations.iter().enumerate().map(|(i, &g)| {
                let x0 = i as f64 - 0.4 + j as f64 * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + width * 0.9, count(rows, g) as f64)],
                    c.filled(),
                )
            }))?;
        }
        root.present()?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iga::archetypes::ArchetypeSet;
    use crate::iga::evolution::EvolutionConfig;
    use crate::iga::experiment::{experiment, run_experiment};
    use crate::iga::mutation::MutationOperator;
    use crate::iga::users::SimulatedUsers;
    use crate::rng::seeded;

    fn small_runs() -> ExperimentRuns {
        let users = SimulatedUsers::from_individuals(
            &ArchetypeSet::builtin().draw_users(10, &mut seeded(1)),
        )
        .unwrap();
        let base = EvolutionConfig {
            generations: 11,
            ..EvolutionConfig::paper(MutationOperator::Uniform)
        };
        run_experiment(
            &experiment("operators", &base).unwrap(),
            &users,
            2,
            1,
            &|| {},
        )
        .unwrap()
    }

    #[test]
    fn figures_are_svg_with_every_setting_in_the_legend() {
        let runs = small_runs();
        let trend = trend_figure_svg(&runs).unwrap();
        assert!(trend.starts_with("<svg"));
        for label in [
            "uniform",
            "exclusion",
            "shared",
            "simI",
            "max F",
            "generation",
        ] {
            assert!(trend.contains(label), "{label}");
        }
        let bars = runs_above_svg(&runs, true).unwrap();
        assert!(bars.contains("simI &gt; 0.60") || bars.contains("simI > 0.60"));
        // Table 4 generations within G = 11 label the groups.
        assert!(
            bars.contains("\n5\n") && bars.contains("\n10\n"),
            "group labels"
        );
        assert!(bars.contains("<rect"));
    }
}
