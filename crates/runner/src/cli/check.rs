//! `slosh check`: the design, estimates and warnings of a study, writing nothing.

use super::{human_duration, round_2};
use crate::budget::{human_bytes, round_sig};
use crate::error::UsageError;
use crate::exec;
use crate::study::{Study, level_index};
use anyhow::Result;
use slosh_core::{Cargo, Scheme, TankerModel, lagged_amplification_factors};
use std::path::Path;
use std::process::ExitCode;

pub(super) fn cmd_check(path: &Path) -> Result<ExitCode> {
    let study = Study::load(path)?;
    let d = &study.design;
    println!("study {} ({})", study.name, path.display());
    if let Some(desc) = &study.description {
        println!("  {}", desc.trim());
    }
    let base = &study.base;
    println!(
        "  cargo {}, scheme {}, dt {} s, fill {}, maneuver {}",
        base.cargo.as_str(),
        base.solver.scheme.as_str(),
        round_sig(base.solver.dt),
        round_sig(base.tank.fill),
        base.maneuver.kind.as_str()
    );
    if base.maneuver.kind != slosh_sampler::ManeuverKind::SteadyState {
        let l = &base.solver.liquids;
        println!(
            "  {}",
            crate::study::liquids_line(
                l.roll.as_str(),
                l.pitch.as_str(),
                base.tank.slosh_model.as_str()
            )
        );
    }
    if let Some(srt) = study.static_rollover_threshold() {
        println!(
            "  {} slosh model; static rollover threshold {:.4} g rigid, {:.4} g sloshing",
            base.tank.slosh_model.as_str(),
            srt.rigid,
            srt.sloshing
        );
    }
    if study.factors.is_empty() {
        println!("  no factors: one cell");
    }
    if let Some(s) = &study.subset {
        let inputs = study.normal_inputs().map_err(UsageError)?;
        println!(
            "  subset simulation of P({} >= {}): {} runs per level, p0 {}, at most {} levels; \
             {} standard normals per run ({} of speed noise)",
            s.metric,
            s.threshold,
            s.settings.samples_per_level,
            s.settings.p0,
            s.settings.max_levels,
            inputs.len(),
            inputs.profile_len()
        );
    }
    match &study.design_spec {
        slosh_sampler::DesignSpec::Random {
            method,
            samples,
            factors,
        } => {
            let method = format!("{method:?}").to_lowercase();
            println!("  random design: {method}, {samples} point(s)");
            for ((key, dist), factor) in factors.iter().zip(&study.factors) {
                match &factor.labels {
                    Some(levels) => println!(
                        "  factor {key}: one of {}, each equally likely",
                        levels.join(", ")
                    ),
                    None => println!("  factor {key}: {dist}"),
                }
            }
        }
        slosh_sampler::DesignSpec::Saltelli(spec) => {
            let dim = spec.factors.len() as u64;
            let (k, formula) = if spec.second_order {
                (2 * dim + 2, "N (2D+2)")
            } else {
                (dim + 2, "N (D+2)")
            };
            println!(
                "  saltelli design: N = {} base points, D = {dim} factors, R = {} scramble(s){}: \
                 {formula} x R = {} x {k} x {} = {} runs",
                spec.samples,
                spec.scrambles,
                if spec.second_order {
                    ", second order"
                } else {
                    ""
                },
                spec.samples,
                spec.scrambles,
                d.n_runs()
            );
            for (key, dist) in &spec.factors {
                println!("  factor {key}: {dist}");
            }
        }
        slosh_sampler::DesignSpec::Morris(spec) => {
            let dim = spec.factors.len() as u64;
            println!(
                "  morris design: r = {} trajectories on {} levels, D = {dim} factors: \
                 r (D+1) = {} runs",
                spec.trajectories,
                spec.levels,
                d.n_runs()
            );
            for (key, dist) in &spec.factors {
                println!("  factor {key}: {dist}");
            }
        }
        slosh_sampler::DesignSpec::Points(rows) => {
            println!(
                "  points design: {} row(s) of {} ({} column(s) of factors{}{})",
                rows.len(),
                study.points_name.as_deref().unwrap_or("design.file"),
                study.factors.len(),
                if study.point_ids.is_some() {
                    ", ids"
                } else {
                    ""
                },
                if rows.has_seeds() { ", seeds" } else { "" }
            );
            for (i, f) in study.factors.iter().enumerate() {
                match &f.labels {
                    Some(labels) => {
                        let present: std::collections::BTreeSet<usize> = rows
                            .column(i)
                            .map(|v| level_index(v, labels.len()))
                            .collect();
                        let names: Vec<&str> =
                            present.iter().map(|&l| labels[l].as_str()).collect();
                        println!("  factor {}: {}", f.key, names.join(", "));
                    }
                    None => {
                        let (lo, hi) = rows.column_range(i);
                        println!(
                            "  factor {}: from {} to {}",
                            f.key,
                            round_sig(lo),
                            round_sig(hi)
                        );
                    }
                }
            }
        }
        _ => {
            for (i, f) in study.factors.iter().enumerate() {
                let mut seen: Vec<f64> = Vec::new();
                for c in 0..d.n_cells().min(100_000) {
                    let v = d.cell_factors(c)[i];
                    if !seen.contains(&v) {
                        seen.push(v);
                    }
                }
                let levels: Vec<String> = seen
                    .iter()
                    .map(|v| match &f.labels {
                        Some(l) => l[level_index(*v, l.len())].clone(),
                        None => round_sig(*v),
                    })
                    .collect();
                println!(
                    "  factor {}: {} level(s): {}",
                    f.key,
                    levels.len(),
                    levels.join(", ")
                );
            }
        }
    }
    let runs = d.n_runs();
    let chunks = runs.div_ceil(study.output.chunk_size);
    if study.subset.is_none() {
        println!(
            "  {} cell(s) x {} replicate(s) = {} run(s), in {} part(s) of up to {} runs",
            d.n_cells(),
            d.replicates(),
            runs,
            chunks,
            study.output.chunk_size
        );
    }
    println!("  output: {}", study.output.dir.display());
    if let Some(an) = &study.analysis {
        let metrics: Vec<String> = an.metrics.iter().map(|m| format!("\"{m}\"")).collect();
        println!(
            "  analysis: metrics {}, {} bootstrap resamples, confidence {}",
            metrics.join(", "),
            an.resamples,
            an.confidence
        );
    }
    let b = &study.budget;
    println!(
        "  per run: {} s simulated, {} samples{}; memory: {} of inputs per thread{}",
        round_sig(b.run_seconds),
        b.samples_per_run,
        if b.rk4_steps_per_run > 0.0 {
            format!(", {:.3e} RK4 steps", b.rk4_steps_per_run)
        } else {
            String::new()
        },
        human_bytes(b.input_bytes_per_thread),
        // A subset study's levels are its parts, and it has no summary: their memory is
        // given with the levels below.
        if study.subset.is_some() {
            String::new()
        } else {
            format!(
                ", {} per part, {} for the summary",
                human_bytes(b.chunk_bytes),
                human_bytes(b.summary_bytes)
            )
        }
    );

    let threads = exec::worker_threads(None, study.output.chunk_size.min(d.n_runs()));
    let timing = exec::time_runs(&study, threads)?;
    let failed = timing.failures.clone();
    let per_run = timing.wall_per_run;
    let time = |runs: u64| per_run * runs as f64;
    let timing = format!(
        "on {threads} thread(s) ({} ms of wall time per run, from {} sample run(s) stepped as \
         slosh run steps them, after a warm-up)",
        round_sig(round_2(per_run * 1e3)),
        timing.sampled
    );
    if let Some(s) = &study.subset {
        print_subset_size(&study, s, &time, &timing, threads)?;
    } else {
        // The summary is built once every run is done, reading every part.
        let summary = d.n_cells() as f64 * crate::budget::SUMMARY_SECONDS_PER_CELL;
        let total = crate::budget::RUN_FIXED_SECONDS + time(runs) + summary;
        println!(
            "  estimated run time: {} {timing}{}",
            human_duration(total),
            if summary >= 0.01 {
                format!(", and {} for the summary", human_duration(summary))
            } else {
                String::new()
            }
        );
        let (part_bytes, summary_bytes) = crate::exec::study_output_bytes(&study);
        println!(
            "  in all: {runs} run(s), about {} on {threads} thread(s), about {} on disk ({} of \
             parts, {} of summary)",
            human_duration(total),
            human_bytes(round_2(part_bytes + summary_bytes)),
            human_bytes(round_2(part_bytes)),
            human_bytes(round_2(summary_bytes))
        );
    }

    // What `slosh run` will need, against what this machine has now (it refuses more).
    let memory = study.budget.memory_bytes(threads);
    let available = crate::budget::available_memory();
    let (part_bytes, summary_bytes) = crate::exec::study_output_bytes(&study);
    let disk = part_bytes + summary_bytes;
    let free = crate::budget::available_disk(&study.output.dir);
    let shown = |b: Option<f64>| b.map_or("unknown".to_string(), human_bytes);
    println!(
        "  needs: about {} of memory on {threads} thread(s) ({} available), about {} on disk \
         ({} free under {})",
        human_bytes(memory),
        shown(available),
        human_bytes(disk),
        shown(free),
        study.output.dir.display()
    );
    let mut warnings = failed;
    for refusal in [
        crate::budget::check_available("memory", memory, available, "slosh run refuses it"),
        crate::budget::check_available(
            &format!("disk space under {}", study.output.dir.display()),
            disk,
            free,
            "slosh run refuses it (or give it --out on a larger file system)",
        ),
    ] {
        if let Err(e) = refusal {
            warnings.push(e);
        }
    }
    warnings.extend(study.warnings.iter().cloned());
    if let Some(w) = exec::describe_out_dir(&study.output.dir) {
        warnings.push(w);
    }
    let mut plants_checked = 0;
    for c in 0..d.n_cells().min(1000) {
        let Ok(config) = study.config_for(&d.cell_factors(c)) else {
            continue;
        };
        if config.solver.scheme != Scheme::PaperLagged {
            continue;
        }
        plants_checked += 1;
        if let Ok(model) = TankerModel::new(&config.vehicle, &config.tank, config.cargo) {
            let (r, p) = lagged_amplification_factors(&model, config.solver.dt);
            if r > 1.0 || p > 1.0 {
                warnings.push(format!(
                    "cell {c}: the paper-lagged scheme's amplification factor is {r:.4} (roll), \
                     {p:.4} (pitch) at dt = {} s: above 1 every run will diverge; use exact-foh",
                    config.solver.dt
                ));
                if warnings.len() > 5 {
                    break;
                }
            }
        }
        if plants_checked > 50 {
            break;
        }
    }
    if base.solver.scheme == Scheme::ExactZoh {
        warnings.push("exact-zoh holds inputs constant over a step: first order in dt".into());
    }
    if base.cargo == Cargo::Sloshing && base.solver.scheme == Scheme::Rk4 {
        warnings.push("rk4 integrates the nonlinear equations: much slower than exact-foh".into());
    }
    if warnings.is_empty() {
        println!("no warnings");
    } else {
        println!("warnings:");
        for w in warnings {
            println!("  - {w}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The size of a subset study: level 0 runs `N` runs, each further level `N - N_c` (its `N_c`
/// chains' seeds are runs of the level before; fewer when a step leaves the support), and
/// the study stops at the first level that reaches the threshold, after `max_levels` levels
/// at most: the totals are upper bounds, and say so.
fn print_subset_size(
    study: &Study,
    s: &crate::study::SubsetSpec,
    time: &dyn Fn(u64) -> f64,
    timing: &str,
    threads: usize,
) -> Result<()> {
    let n = s.settings.samples_per_level as u64;
    let chains = ((s.settings.p0 * n as f64).round() as u64).max(1);
    let further = n - chains;
    let levels = s.settings.max_levels as u64;
    let runs = n + (levels - 1) * further;
    study.normal_inputs().map_err(UsageError)?;
    println!(
        "  level 0: {n} runs; then {further} runs per further level ({chains} chain(s) of \
         about {} states, whose seeds are runs of the level before); at most {levels} levels, \
         each one part",
        n / chains
    );
    println!(
        "  estimated run time: {} for level 0, {} per further level {timing}",
        human_duration(time(n)),
        human_duration(time(further))
    );
    let (part_bytes, state_bytes) = crate::exec::study_output_bytes(study);
    println!(
        "  in all: at most {runs} run(s) in {levels} levels (an upper bound: the study stops \
         at the first level that reaches the threshold), about {} on {} thread(s) at most, \
         about {} on disk at most ({} of parts, {} of saved state and result)",
        human_duration(time(runs)),
        // The threads the time per run was measured on.
        threads,
        human_bytes(round_2(part_bytes + state_bytes)),
        human_bytes(round_2(part_bytes)),
        human_bytes(round_2(state_bytes))
    );
    println!(
        "  memory of the levels: about {} at most (the runs' standard normals, their records \
         and the saved state)",
        human_bytes(round_2(study.budget.subset_bytes))
    );
    Ok(())
}
