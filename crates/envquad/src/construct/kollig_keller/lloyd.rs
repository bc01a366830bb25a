//! Plain Lloyd relaxation from random directions (Kollig & Keller §3, first algorithm):
//! the baseline whose max weight decays only like O(N^{-1/2}) (their Figure 3).

use crate::construct::output::{assemble, make_rule, rule_stats};
use crate::construct::voronoi::pyramid::PixelField;
use crate::construct::voronoi::relax::Relaxer;
use crate::construct::{BuildOutput, BuildParams, HistoryRow, Progress};
use crate::error::Result;
use crate::random::Pcg32;
use crate::sphere::{uniform_sphere, Vec3};
use serde_json::json;

pub(crate) fn build_lloyd(field: &PixelField, p: &BuildParams, progress: Option<&(dyn Fn(Progress) + Sync)>) -> Result<BuildOutput> {
    let theta = p.threshold_rad();
    let mut rng = Pcg32::new(p.seed, 0);
    // Drawn in the map's own frame, so that rotating the map rotates the rule.
    let rot = field.map().world_from_env;
    let sites: Vec<Vec3> = (0..p.n).map(|_| rot.apply(uniform_sphere(&mut rng))).collect();
    let mut r = Relaxer::new(field, sites, p.n);
    let all: Vec<usize> = (0..p.n).collect();
    let norm = field.norm();
    let mut history = Vec::new();
    let mut iters = 0;
    let converged = loop {
        if p.cancelled() {
            return Err(crate::Error::Cancelled);
        }
        r.compute(&all);
        let max_w = r.cells.iter().map(|c| norm.of(c.m.energy_rgb)).fold(0.0, f64::max);
        history.push(HistoryRow {
            n: p.n,
            iteration: iters,
            max_weight: max_w,
            max_decentration_deg: r.max_decentration().to_degrees(),
            composite_max_weight: None,
            composite_max_decentration_deg: None,
            steering_level: 0,
        });
        if let Some(f) = progress {
            f(Progress { n: p.n, target: p.n, max_weight: max_w });
        }
        if r.max_decentration() <= theta {
            break true;
        }
        if iters >= p.max_iterations {
            break false;
        }
        r.move_to_centroids(&all, theta);
        iters += 1;
    };
    let mut stats = rule_stats(field, &r.cells, &r.decentration);
    stats.insert("iterations".into(), json!(iters));
    stats.insert("converged".into(), json!(converged));
    stats.insert("cell_evaluations".into(), json!(r.cell_evals));
    let rule = make_rule(&r.sites, &r.cells);
    Ok(BuildOutput { rules: assemble(field, p, vec![rule], None, stats), history })
}
