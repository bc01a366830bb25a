//! Interleaved quadrature rules (Kollig & Keller §4.2): M rules of N directions each,
//! relaxed so that every separate rule and the composite rule of all M·N directions meet
//! the requirements of §2.
//!
//! The paper's steps, as done here:
//! 1. An initial rule by the incremental scheme.
//! 2. M−1 copies with every direction drawn uniformly in a cone of half-angle α (paper:
//!    α = 0.01) around it.
//! 3. One Lloyd step on each separate rule (its own Voronoi tessellation) — steps 3 and 4.
//! 4. One Lloyd step on the composite rule (the tessellation of all M·N directions) — steps
//!    5 and 6; these two repeated k times (paper: k = 4) — step 7.
//! 5. The separate weights `B_{j,i}` and the composite weights `B̃_{j,i}` from the final
//!    directions — step 8.

use crate::construct::kollig_keller::incremental::relax_incremental;
use crate::construct::output::{assemble, make_rule, rule_stats};
use crate::construct::voronoi::pyramid::PixelField;
use crate::construct::voronoi::relax::Relaxer;
use crate::construct::{BuildOutput, BuildParams, HistoryRow, Progress};
use crate::error::Result;
use crate::random::Pcg32;
use crate::sphere::{sample_cone_uniform, Vec3};
use rayon::prelude::*;
use serde_json::json;

pub(crate) fn build_interleaved(field: &PixelField, p: &BuildParams, progress: Option<&(dyn Fn(Progress) + Sync)>) -> Result<BuildOutput> {
    let (n, m) = (p.n, p.m);
    let norm = field.norm();
    let mut history = Vec::new();
    let (initial, init_stats) = relax_incremental(field, p, progress, &mut history);
    history.clear();
    let mut rules: Vec<Vec<Vec3>> = vec![initial.sites.clone()];
    for j in 1..m {
        let mut rng = Pcg32::new(p.seed, 1 + j as u64);
        rules.push(initial.sites.iter().map(|&d| sample_cone_uniform(d, p.interleave_alpha_rad, rng.next_f64(), rng.next_f64())).collect());
    }
    let max_w = |r: &Relaxer| r.cells.iter().map(|c| norm.of(c.m.energy_rgb)).fold(0.0, f64::max);
    let mut round_stats = Vec::new();
    // The cells of the last round, at the final directions: step 8's weights.
    let mut final_separate: Vec<Relaxer> = Vec::with_capacity(m);
    let mut final_composite = None;
    // Each round: separate steps, then a composite step. Records the values measured before moving.
    for k in 0..=p.interleave_rounds {
        if p.cancelled() {
            return Err(crate::Error::Cancelled);
        }
        let last = k == p.interleave_rounds;
        // All M rules' cells in one parallel batch (each rule's cells in parallel too): one
        // wait for the slowest cell per round instead of one per rule. Every cell is computed
        // on its own, so the result does not depend on the scheduling.
        let relaxed: Vec<Relaxer> = rules
            .par_iter_mut()
            .map(|rule| {
                let mut r = Relaxer::new(field, std::mem::take(rule), n);
                r.compute_all();
                r
            })
            .collect();
        let (mut sep_w, mut sep_dec) = (0.0f64, 0.0f64);
        for (rule, mut r) in rules.iter_mut().zip(relaxed) {
            sep_w = sep_w.max(max_w(&r));
            sep_dec = sep_dec.max(r.max_decentration());
            if last {
                *rule = r.sites.clone();
                final_separate.push(r);
            } else {
                let all: Vec<usize> = (0..n).collect();
                r.move_to_centroids(&all, 0.0);
                *rule = r.sites;
            }
        }
        let mut c = Relaxer::new(field, rules.concat(), n * m);
        c.compute_all();
        let (comp_w, comp_dec) = (max_w(&c), c.max_decentration());
        history.push(HistoryRow {
            n,
            iteration: k,
            max_weight: sep_w,
            max_decentration_deg: sep_dec.to_degrees(),
            composite_max_weight: Some(comp_w),
            composite_max_decentration_deg: Some(comp_dec.to_degrees()),
            steering_level: 0,
        });
        round_stats.push(json!({
            "round": k,
            "separate_max_weight": sep_w,
            "separate_max_decentration_deg": sep_dec.to_degrees(),
            "composite_max_weight": comp_w,
            "composite_max_decentration_deg": comp_dec.to_degrees(),
        }));
        if let Some(f) = progress {
            f(Progress { n, target: n, max_weight: comp_w });
        }
        if last {
            final_composite = Some(c);
        } else {
            // Step 6 moves the directions to the composite centroids; the separate steps
            // of the next round see them.
            let all: Vec<usize> = (0..n * m).collect();
            c.move_to_centroids(&all, 0.0);
            for (j, rule) in rules.iter_mut().enumerate() {
                rule.copy_from_slice(&c.sites[j * n..(j + 1) * n]);
            }
        }
    }
    // Step 8: the weights of each separate rule and of the composite rule at the final
    // directions — the cells the last round computed (it moves nothing).
    let mut out_rules = Vec::with_capacity(m);
    let mut sep_cells = Vec::new();
    let mut sep_dec = Vec::new();
    for r in &final_separate {
        out_rules.push(make_rule(&r.sites, &r.cells));
        sep_cells.extend(r.cells.iter().cloned());
        sep_dec.extend(r.decentration.iter().copied());
    }
    let c = final_composite.expect("the loop runs at least once");
    let composite = make_rule(&c.sites, &c.cells);
    let mut stats = rule_stats(field, &sep_cells, &sep_dec);
    let comp = rule_stats(field, &c.cells, &c.decentration);
    stats.insert("composite".into(), serde_json::Value::Object(comp));
    stats.insert("rounds".into(), json!(round_stats));
    stats.insert("initial_rule".into(), serde_json::Value::Object(init_stats));
    Ok(BuildOutput { rules: assemble(field, p, out_rules, Some(composite), stats), history })
}
