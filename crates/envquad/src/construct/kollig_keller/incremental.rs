//! The paper's incremental scheme (Kollig & Keller §3, second algorithm):
//! start with one direction, relax; insert a new direction next to the direction with the
//! largest weight ‖B_i'‖, relax; … until N.
//!
//! **"Next to"** is made precise as a split of the heaviest cell along its principal axis:
//! with `c` the cell's centroid and `σ², e` the largest eigenvalue and eigenvector of the
//! cell's covariance in the tangent plane at `c`, the two directions are `exp_c(±0.8 σ e)`
//! (0.8σ is where the centroids of the two halves of a Gaussian lie); the old direction moves
//! to the one nearer to it and the new one takes the other (so the sign of `e`, which a
//! rotation of the map may flip, never swaps the two indices). Centroid and covariance are weighted by mass × radiance,
//! `w‖L‖²`, rather than by mass: for a uniform cell that is the same, but for a sun inside a
//! large sky cell it places both directions on the sun instead of in the sky around it. On the
//! shared maps this lowered the worst max-weight ratio for N ≤ 512 from 2.25 to 1.13
//! (rooitou_park), 2.14 to 1.75 (st_fagans_interior) and 2.06 to 1.45 (studio_small_03).
//! Lloyd relaxation then runs locally, on the cells whose shape the insertion changed and
//! their neighbours, until none is decentred by more than the tolerance for n
//! ([`crate::construct::Schedule`]: θ_T by default; optionally θ_T·√(N/n), the same tolerance relative
//! to the cell size as the final rule's) — the paper's steps 2–4 restricted to where
//! anything moves. With exact steering (the default below 4 Mi pixels) these steps move one
//! site at a time on an `Ownership` of the pixels, whose cell sums stay exact under every
//! move (`voronoi/ownership.rs`): a step costs one traversal of the boundary it sweeps instead
//! of recomputing the cell and all its neighbours. With coarse steering, and for an
//! interleaved rule's initial rule, they recompute whole cells (coarse or exact), in parallel.
//!
//! **Halvings** (`Steering::Auto`, N ≥ [`HALVINGS_MIN_N`], maps below 4 Mi pixels): the first
//! half of the insertions is relaxed on halvings of the map ([`crate::construct::kollig_keller::steering_levels`]), each
//! rule of n directions on the coarsest with 256 pixels a direction, then carried to the next
//! finer one (`Growth::refine`); the cell to split is still computed on the map itself. On a
//! halving the tolerance is never below one of its pixels (`steering_levels::tolerance_on`):
//! finer than that, the steps only shuffle 2×2 blocks that the finer map redoes anyway. The
//! paper, too, steered on a sampling of the sphere coarser than the image (§3: uniform samples).
//!
//! **Unsplittable cells** (not treated in the paper): a cell whose mass sits in one pixel —
//! a sun a few pixels wide — cannot be split any further; inserting beside it forever would
//! stall. A cell whose heaviest pixel holds at least [`DOMINATED_FRACTION`] of its mass is
//! therefore skipped when choosing the cell to split; its weight is within 5% of the lower
//! bound that pixel sets. Only when every cell is so dominated is the heaviest cell with at
//! least two lit pixels split anyway.
//!
//! After the last insertion a final pass recomputes every cell exactly from scratch and,
//! should any decentration exceed θ_T, relaxes those cells' neighbourhoods with exact
//! whole-cell Lloyd steps until none does (bounded by `max_iterations`; the stats say
//! whether it converged).

use crate::construct::voronoi::cell::Cell;
use crate::construct::voronoi::ownership::{Ownership, Sums};
use crate::sphere::uniform_sphere;
use crate::construct::kollig_keller::max_tree::MaxTree;
use crate::construct::output::{assemble, make_rule, rule_stats};
use crate::construct::voronoi::pyramid::PixelField;
use crate::construct::voronoi::relax::{centroid, Relaxer};
use crate::construct::kollig_keller::steering_levels::{coarse_levels, last_steered_on, level_for, tolerance_on, HALVINGS_MIN_N};
use crate::construct::{BuildOutput, BuildParams, HistoryRow, Progress};
use crate::error::Result;
use crate::random::Pcg32;
use crate::sphere::{exp_map, Frame, Vec3};
use serde_json::json;

/// **Coarse steering** ([`crate::construct::Steering`]): the Lloyd steps between insertions integrate
/// *coarse* cells — a pyramid node smaller than 1/12 of the radius of a cap of area 4π/n and
/// lighter than 2% of a mean cell is not opened; the cell takes the share of it that lies on
/// its side of each bisector the node straddles, estimated linearly from the distance of the
/// node's centre to the plane. That makes an insertion's cost nearly independent of the
/// resolution. The final global pass always recomputes every cell exactly and continues with
/// exact Lloyd steps until every decentration is ≤ θ_T, so weights and the convergence test
/// are exact. The shares are continuous in the directions, so the relaxation's path is too
/// (an earlier version gave a node wholly to the site nearest its centre; its jumps made a
/// rotated map give a different rule). By default only maps above this many pixels (4 Mi,
/// e.g. above 2896×1448) are steered coarsely; `Steering::Coarse` asks for it on any map.
pub const COARSE_STEERING_MIN_PIXELS: usize = 1 << 22;

/// A cell whose heaviest pixel carries at least this fraction of its mass is not split.
pub const DOMINATED_FRACTION: f64 = 0.95;

/// Where to put the two directions that replace `cell`'s one: `(moved old, new)`.
pub(crate) fn split_directions(cell: &Cell, site: Vec3) -> (Vec3, Vec3) {
    // A lit full cell has radiance-weighted mass; a lean one (`integrate_cell`) has none.
    debug_assert!(cell.m.mass == 0.0 || cell.m.bright_mass > 0.0, "a split placed from a lean cell (see Relaxer::make_full)");
    // Centre and spread weighted by mass × radiance (w‖L‖²): they follow the brightest part
    // of the cell, so a sun inside a large sky cell is split itself rather than the sky
    // around it; for a uniform cell they are the ordinary mass centroid and covariance.
    let c = if cell.m.bright_mass > 0.0 { cell.m.bright_dir.try_normalized() } else { None }.or_else(|| centroid(cell)).unwrap_or(site);
    let f = Frame::from_normal(c);
    let m = cell.m.bright_mass.max(f64::MIN_POSITIVE);
    let s = cell.m.second;
    // Quadratic form vᵀ S v of the second-moment matrix S = Σ m d dᵀ.
    let q = |a: Vec3, b: Vec3| {
        (a.x * (s[0] * b.x + s[1] * b.y + s[2] * b.z) + a.y * (s[1] * b.x + s[3] * b.y + s[4] * b.z) + a.z * (s[2] * b.x + s[4] * b.y + s[5] * b.z)) / m
    };
    // Tangent-plane covariance at the centroid (the mean tangent offset is 0 there).
    let (ss, st, tt) = (q(f.s, f.s), q(f.s, f.t), q(f.t, f.t));
    let tr = ss + tt;
    let det = ss * tt - st * st;
    let lambda = 0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt();
    let (ex, ey) = if st.abs() > 1e-300 { (lambda - tt, st) } else if ss >= tt { (1.0, 0.0) } else { (0.0, 1.0) };
    let len = (ex * ex + ey * ey).sqrt();
    let e = (f.s * (ex / len) + f.t * (ey / len)).normalized();
    // Never less than a tiny offset, so that the two directions differ.
    let sigma = lambda.max(0.0).sqrt().max(1e-6);
    let step = e * (0.8 * sigma);
    let (a, b) = (exp_map(c, -step), exp_map(c, step));
    // The old direction keeps the half nearer to it. The sign of `e` is arbitrary (a rotated
    // map can flip it); nearness is not, so the same direction keeps the same index, and with
    // it its search radius, whatever the map's orientation.
    if a.dot(site) >= b.dot(site) {
        (a, b)
    } else {
        (b, a)
    }
}

fn splittable(cell: &Cell) -> bool {
    cell.m.lit_pixels >= 2 && cell.m.max_pixel_mass < DOMINATED_FRACTION * cell.m.mass
}

/// The cell to split next: the heaviest splittable one, else the heaviest with two lit pixels.
fn pick(r: &Relaxer, norm: crate::construct::Norm) -> Option<usize> {
    let weight = |i: usize| norm.of(r.cells[i].m.energy_rgb);
    let best = |ok: &dyn Fn(&Cell) -> bool| {
        (0..r.len()).filter(|&i| ok(&r.cells[i])).max_by(|&a, &b| weight(a).total_cmp(&weight(b)).then(b.cmp(&a)))
    };
    best(&splittable).or_else(|| best(&|c: &Cell| c.m.lit_pixels >= 2))
}

/// [`pick`] on the moments of `own`: the heaviest cell is recomputed exactly (its heaviest
/// pixel is not tracked by `own`) and split if it is splittable; otherwise it is remembered
/// as unsplittable until its pixels change, and the next heaviest is tried. On return the
/// picked cell of `r.cells` is exact — on `fine`, the map itself, when `r` steers on a
/// halving of it, so that its heaviest pixel and second moments, which decide whether and
/// where it is split, are those of the map and not of 2×2 blocks. `leaders` must be up to
/// date on entry and is on return.
fn pick_owned(r: &mut Relaxer, own: &mut Ownership, leaders: &mut Leaders, unsplittable_at: &mut [Option<u64>], fine: Option<&PixelField>) -> Option<usize> {
    let exact = |r: &mut Relaxer, own: &mut Ownership, leaders: &mut Leaders, unsplittable_at: &[Option<u64>], i: usize| {
        match fine {
            Some(f) => r.cells[i] = r.cell_on(f, i),
            None => {
                r.make_full(i);
                // The fresh sums replace the running ones (same pixels; no accumulated rounding).
                own.moments[i] = Sums::of(&r.cells[i].m);
            }
        }
        leaders.refresh(r, own, unsplittable_at, i);
    };
    // Heavier first; among equal weights the lower index, as in `pick` (and `MaxTree`).
    while let Some((i, _)) = leaders.pickable.max().filter(|&(_, w)| w > f64::NEG_INFINITY) {
        exact(r, own, leaders, unsplittable_at, i);
        if splittable(&r.cells[i]) {
            return Some(i);
        }
        unsplittable_at[i] = Some(own.version[i]);
        leaders.pickable.set(i, f64::NEG_INFINITY);
    }
    let weight = |i: usize| leaders.weight.key(i);
    let i = (0..r.len()).filter(|&i| own.moments[i].lit_pixels >= 2).max_by(|&a, &b| weight(a).total_cmp(&weight(b)).then(b.cmp(&a)))?;
    exact(r, own, leaders, unsplittable_at, i);
    Some(i)
}

/// The heaviest light, the heaviest one that may be split and the largest decentration of an
/// owned rule, kept up to date from [`Relaxer::owned_log`]: O(log n) for each cell an
/// insertion changes, where scanning every cell after every insertion made the build O(N²)
/// (at N = 3000 on a 1024×512 map those scans were 4% of the instructions).
struct Leaders {
    norm: crate::construct::Norm,
    /// ‖B_i‖ of every cell by its running sums, as [`pick`] weighs them.
    weight: MaxTree,
    /// The same, but −∞ for a cell found unsplittable at its current version.
    pickable: MaxTree,
    decentration: MaxTree,
}

impl Leaders {
    fn new(r: &Relaxer, own: &Ownership, norm: crate::construct::Norm, unsplittable_at: &[Option<u64>]) -> Self {
        let keys: Vec<[f64; 3]> = (0..r.len()).map(|i| Self::keys(norm, r, own, unsplittable_at, i)).collect();
        let tree = |k: usize| MaxTree::new(keys.iter().map(|c| c[k]).collect());
        Leaders { norm, weight: tree(0), pickable: tree(1), decentration: tree(2) }
    }

    /// Cell `i`'s keys in the three trees: its weight, the same or −∞ when it was found
    /// unsplittable at its current version, its decentration.
    fn keys(norm: crate::construct::Norm, r: &Relaxer, own: &Ownership, unsplittable_at: &[Option<u64>], i: usize) -> [f64; 3] {
        let w = norm.of(own.moments[i].energy_rgb);
        [w, if unsplittable_at[i] == Some(own.version[i]) { f64::NEG_INFINITY } else { w }, r.decentration[i]]
    }

    /// Takes in the cells named by `r.owned_log` (which it empties) and any new ones.
    fn update(&mut self, r: &mut Relaxer, own: &Ownership, unsplittable_at: &[Option<u64>]) {
        let mut log = r.owned_log.take().expect("the owned log is kept while leaders are");
        for i in self.weight.len()..r.len() {
            let [w, p, d] = Self::keys(self.norm, r, own, unsplittable_at, i);
            self.weight.push(w);
            self.pickable.push(p);
            self.decentration.push(d);
        }
        // A cell is named once per move that changes it: a dozen times an insertion.
        log.sort_unstable();
        log.dedup();
        for &c in &log {
            self.refresh(r, own, unsplittable_at, c as usize);
        }
        log.clear();
        r.owned_log = Some(log);
        // The scans they replace, in builds with debug assertions (the tests).
        #[cfg(debug_assertions)]
        {
            let weight: Vec<f64> = own.moments.iter().map(|m| self.norm.of(m.energy_rgb)).collect();
            let pickable = (0..r.len()).filter(|&i| unsplittable_at[i] != Some(own.version[i])).max_by(|&a, &b| weight[a].total_cmp(&weight[b]).then(b.cmp(&a)));
            assert_eq!(self.pickable.max().filter(|&(_, w)| w > f64::NEG_INFINITY).map(|(i, _)| i), pickable, "the splittable heaviest cell");
            assert_eq!(self.maxima(), (weight.iter().copied().fold(0.0, f64::max), r.max_decentration()), "the largest weight and decentration");
        }
    }

    fn refresh(&mut self, r: &Relaxer, own: &Ownership, unsplittable_at: &[Option<u64>], i: usize) {
        let [w, p, d] = Self::keys(self.norm, r, own, unsplittable_at, i);
        self.weight.set(i, w);
        self.pickable.set(i, p);
        self.decentration.set(i, d);
    }

    /// The largest weight and decentration (0 without cells), as [`Growth::max_weight`] and
    /// [`Relaxer::max_decentration`] give them.
    fn maxima(&self) -> (f64, f64) {
        let of = |t: &MaxTree| t.max().map_or(0.0, |(_, v)| v.max(0.0));
        (of(&self.weight), of(&self.decentration))
    }
}

/// What the insertions of every steering level share: parameters, counters, history.
struct Growth<'a> {
    p: &'a BuildParams,
    theta: f64,
    norm: crate::construct::Norm,
    progress: Option<&'a (dyn Fn(Progress) + Sync)>,
    history: &'a mut Vec<HistoryRow>,
    dominated_splits: usize,
    local_rounds: usize,
    /// Whole-cell evaluations and ownership moves on coarser levels.
    coarse_cell_evals: u64,
    coarse_moves: u64,
    /// The halving (0: the map itself) the current relaxer works on.
    level: u32,
    /// The map itself while steering on a halving of it.
    fine: Option<&'a PixelField<'a>>,
}

impl Growth<'_> {
    /// Largest weight of the current rule.
    fn max_weight(&self, r: &Relaxer, own: &Option<Ownership>) -> f64 {
        match own {
            Some(o) => o.moments.iter().map(|m| self.norm.of(m.energy_rgb)).fold(0.0, f64::max),
            None => r.cells.iter().map(|c| self.norm.of(c.m.energy_rgb)).fold(0.0, f64::max),
        }
    }

    /// The tolerance of a relaxation on `field` when the schedule asks for `theta`: on a
    /// halving never below one of its pixels ([`tolerance_on`]).
    fn tolerance(&self, field: &PixelField, theta: f64) -> f64 {
        if self.fine.is_some() {
            tolerance_on(field.map(), theta)
        } else {
            theta
        }
    }

    fn push_history(&mut self, r: &Relaxer, own: &Option<Ownership>, iteration: usize) -> f64 {
        let mw = self.max_weight(r, own);
        self.record(r.len(), iteration, mw, r.max_decentration());
        mw
    }

    /// A row of the history: `n` directions after `iteration` rounds, their largest weight and
    /// decentration (radians).
    fn record(&mut self, n: usize, iteration: usize, mw: f64, max_decentration: f64) {
        self.history.push(HistoryRow {
            n,
            iteration,
            max_weight: mw,
            max_decentration_deg: max_decentration.to_degrees(),
            composite_max_weight: None,
            composite_max_decentration_deg: None,
            steering_level: self.level,
        });
    }

    /// Inserts directions (each next to the heaviest light, then relaxed locally) until `r`
    /// has `until` of them or no cell can be split.
    fn grow(&mut self, r: &mut Relaxer, own: &mut Option<Ownership>, unsplittable_at: &mut Vec<Option<u64>>, until: usize) {
        let field = r.field;
        let mut changed = Vec::new();
        let mut leaders = own.as_ref().map(|o| {
            r.owned_log = Some(Vec::new());
            Leaders::new(r, o, self.norm, unsplittable_at)
        });
        // A cancelled build stops inserting; `build` then discards the rule (crate::cancel).
        while r.len() < until && !self.p.cancelled() {
            if let Some(o) = own.as_mut().filter(|o| !o.is_flat() && Ownership::flat_pays(field, r.len())) {
                o.flatten(field);
            }
            let picked = match (own.as_mut(), leaders.as_mut()) {
                // Complete on the map itself (`fine`) when steering on a halving.
                (Some(o), Some(l)) => pick_owned(r, o, l, unsplittable_at, self.fine),
                _ => pick(r, self.norm).inspect(|&i| r.make_full(i)),
            };
            let Some(i) = picked else { break };
            if !splittable(&r.cells[i]) {
                self.dominated_splits += 1;
            }
            let (old_dir, new_dir) = split_directions(&r.cells[i], r.sites[i]);
            r.over_relaxation = if own.is_some() { crate::construct::OWNED_OVER_RELAXATION } else { crate::construct::LOCAL_OVER_RELAXATION };
            let theta_n = self.tolerance(field, self.p.schedule.threshold_at(self.theta, r.len() + 1, self.p.n));
            let rounds = match own {
                Some(o) => {
                    changed.clear();
                    r.move_owned(o, i, old_dir, &mut changed);
                    let j = r.insert_owned(o, new_dir, i, &mut changed);
                    unsplittable_at.push(None);
                    changed.extend([i as u32, j as u32]);
                    r.relax_owned(o, &changed, theta_n, self.p.max_iterations).0
                }
                None => {
                    r.relocate(i, old_dir);
                    let j = r.push_near(new_dir, i);
                    r.relax_local(&[i, j], theta_n, self.p.max_iterations).0
                }
            };
            r.over_relaxation = 1.0;
            self.local_rounds += rounds;
            let mw = match (own.as_ref(), leaders.as_mut()) {
                (Some(o), Some(l)) => {
                    l.update(r, o, unsplittable_at);
                    let (mw, md) = l.maxima();
                    self.record(r.len(), rounds, mw, md);
                    mw
                }
                _ => self.push_history(r, own, rounds),
            };
            if let Some(f) = self.progress {
                f(Progress { n: r.len(), target: self.p.n, max_weight: mw });
            }
        }
        r.owned_log = None;
    }

    /// A relaxer on `field` for `sites` (exact pixel ownership when `owned`, coarse cells when
    /// `coarse`): the first direction relaxed globally (steps 2–4 at n = 1), or the directions
    /// of a coarser level carried over ([`Growth::refine`]).
    fn open<'f, 'm>(&mut self, field: &'f PixelField<'m>, sites: Vec<Vec3>, owned: bool, coarse: bool) -> (Relaxer<'f, 'm>, Option<Ownership>) {
        if !self.history.is_empty() {
            let (r, own) = self.refine(field, sites);
            return (r, Some(own));
        }
        let mut r = Relaxer::new(field, sites, self.p.n);
        r.coarse = coarse;
        // Coarse cells are computed full (`Relaxer::compute_one`): their node threshold
        // follows n, so a cell last computed at a smaller n is not what a fresh computation
        // gives (rooitou_park, N = 300: 16 of 299 picked cells, mass up to 1% apart), and
        // completing a lean one before its split would move the split.
        let mut own = owned.then(|| Ownership::new(field));
        let iters = match &mut own {
            Some(o) => {
                r.update_owned(o, &[0]);
                let theta = self.tolerance(field, self.theta);
                r.relax_owned(o, &[0], theta, self.p.max_iterations).0
            }
            None => r.relax_global(self.theta, self.p.max_iterations).0,
        };
        self.push_history(&r, &own, iters);
        (r, own)
    }

    /// A relaxer and an exact ownership on `field` for the directions `sites` of a coarser
    /// level, relaxed there to the tolerance for their number — by plain Lloyd steps (no
    /// over-relaxation): the change of map moves each centroid by a fraction of a coarse
    /// pixel, a correction to follow, not a path to speed up.
    fn refine<'f, 'm>(&mut self, field: &'f PixelField<'m>, sites: Vec<Vec3>) -> (Relaxer<'f, 'm>, Ownership) {
        let n = sites.len();
        let mut r = Relaxer::new(field, sites, self.p.n);
        let mut own = Ownership::from_sites(field, &r.sites);
        // Flat from the start when the insertions to follow would flatten it anyway
        // (`Growth::grow`): at N = 3000 on a 1024×512 map the refinement of the 512
        // directions carried over from the 512×256 halving is 6 400 moves of cells of about
        // 1 000 pixels, which the walk takes cheaper than the pyramid (st_fagans_interior:
        // 123 → 93 ms, the same moves). Also on a level that only refines (N = 256 passes
        // through 512×256 with 128 directions): −1.1…−3.4% instructions at N = 256 on four
        // shared maps, +2.2% on studio_small_03, whose dark cells are several times the mean.
        if Ownership::flat_pays(field, n) {
            own.flatten(field);
        }
        let all: Vec<u32> = (0..n as u32).collect();
        r.update_owned(&own, &all);
        let theta_n = self.tolerance(field, self.p.schedule.threshold_at(self.theta, n, self.p.n));
        self.local_rounds += r.relax_owned(&mut own, &all, theta_n, self.p.max_iterations).0;
        (r, own)
    }
}

/// What [`revive_empty_cells`] did.
struct Revival {
    revived: usize,
    rounds: usize,
    converged: bool,
}

/// Gives every cell without mass a light to carry, after the final pass (`r`'s cells exact,
/// every decentration ≤ θ_T): its direction is reused for a split of the heaviest
/// splittable cell ([`split_directions`], as an insertion), and the two cells'
/// neighbourhood is relaxed to θ_T with exact whole-cell steps.
///
/// A cell can end empty next to a sun a few pixels wide: the split of a cell holding the
/// sun and some sky places both directions within a pixel of the sun, and when the
/// relaxation leaves one of them in a gap between pixel centres that its neighbours
/// already own, its cell holds no pixel, has no centroid and never moves again — a light of
/// weight 0 (rooitou_park at N = 128…3000, immenstadter_horn at N = 128…3000,
/// studio_small_03 at N = 1024 and 3000 left one to three). A parent whose split leaves the
/// reused direction empty again is not tried twice; when no splittable cell is left the
/// empty cells stay (the stats' `empty_cells` counts them).
fn revive_empty_cells(r: &mut Relaxer, norm: crate::construct::Norm, theta: f64, max_rounds: usize) -> Revival {
    let mut out = Revival { revived: 0, rounds: 0, converged: true };
    let mut tried = vec![false; r.len()];
    let weight = |r: &Relaxer, i: usize| norm.of(r.cells[i].m.energy_rgb);
    // Each attempt revives a cell or rules out a parent; the bound only guards against a
    // relaxation that keeps emptying other cells.
    for _ in 0..2 * r.len() {
        let Some(e) = (0..r.len()).find(|&i| r.cells[i].m.mass <= 0.0 && !tried[i]) else { break };
        // The heaviest splittable cell not tried yet; among equal weights the lower index.
        let parent = (0..r.len())
            .filter(|&i| !tried[i] && splittable(&r.cells[i]))
            .max_by(|&a, &b| weight(r, a).total_cmp(&weight(r, b)).then(b.cmp(&a)));
        let Some(i) = parent else { break };
        r.make_full(i);
        let (old_dir, new_dir) = split_directions(&r.cells[i], r.sites[i]);
        r.relocate(i, old_dir);
        r.relocate_near(e, new_dir, i);
        r.over_relaxation = crate::construct::LOCAL_OVER_RELAXATION;
        let (rounds, converged) = r.relax_local(&[i, e], theta, max_rounds);
        r.over_relaxation = 1.0;
        out.rounds += rounds;
        out.converged &= converged;
        if r.cells[e].m.mass > 0.0 {
            out.revived += 1;
        } else {
            tried[i] = true;
        }
        if !converged {
            break;
        }
    }
    out
}

/// Runs the incremental scheme and returns the relaxer holding the final, exact cells.
pub(crate) fn relax_incremental<'f, 'm>(
    field: &'f PixelField<'m>,
    p: &BuildParams,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
    history: &mut Vec<HistoryRow>,
) -> (Relaxer<'f, 'm>, serde_json::Map<String, serde_json::Value>) {
    let theta = p.threshold_rad();
    let norm = field.norm();
    let mut rng = Pcg32::new(p.seed, 0);
    // Drawn in the map's own frame, so that rotating the map rotates the rule.
    let first = field.map().world_from_env.apply(uniform_sphere(&mut rng));
    // On large maps (or when asked) insertions are relaxed on coarse (approximate) cells; the
    // final pass below is exact either way. See `COARSE_STEERING_MIN_PIXELS` and `Steering`.
    let coarse = p.steering.is_coarse_for(field.map().width() * field.map().height());
    // Exact steering moves one site at a time on an exact pixel ownership. An interleaved
    // rule's initial rule (N = 32 by default, cells of 16 000 pixels and more) keeps the
    // whole-cell steps, in parallel: faster for such large cells (0.16–0.24 s against
    // 0.17–0.25 s for 16 × 32), and their end states made better composites — composite max
    // weight on st_fagans_interior, M = 16, N = 32, seeds 1–6: 0.12–0.19 (mean 0.160) against
    // 0.16–0.22 (mean 0.198) from the ownership steps (2026-12-15).
    let owned = !coarse && p.method != crate::construct::Method::Interleaved;
    // Early insertions of the ownership steps are steered on halvings of the map
    // (`steering_levels`); the maps and their pyramids are built only as far as N needs them.
    let halvings = owned && p.steering == crate::construct::Steering::Auto && p.n >= HALVINGS_MIN_N;
    let level_maps = if halvings { coarse_levels(field.map()) } else { Vec::new() };
    let mut pixels = vec![field.map().width() * field.map().height()];
    pixels.extend(level_maps.iter().map(|m| m.width() * m.height()));
    let start_level = level_for(&pixels, 1);
    let mut g = Growth { p, theta, norm, progress, history, dominated_splits: 0, local_rounds: 0, coarse_cell_evals: 0, coarse_moves: 0, level: start_level as u32, fine: Some(field) };
    let mut sites = vec![first];
    for level in (1..=start_level).rev() {
        // The last n this level steers (`last_steered_on`). Until the first level in use (it
        // relaxes the first direction) a level with nothing to insert is skipped; after it,
        // such a level still refines the rule carried over on its way to the map itself
        // (`Growth::refine` at its finer tolerance): at N = 256, where n ≤ 128 is steered on
        // 256×128 and coarser, passing through 512×256 took st_fagans_interior from 0.199 to
        // 0.180 s (refining 1.4° → 0.72° on the map itself took 743 moves, 0.05 s), and the
        // mean max-weight ratio over N = 128…3000 on five maps from 1.174 to 1.171.
        let until = last_steered_on(&pixels, level, p.n);
        if until <= sites.len() && g.history.is_empty() {
            continue;
        }
        let lf = PixelField::new(&level_maps[level - 1], norm);
        g.level = level as u32;
        let (mut r, mut own) = g.open(&lf, std::mem::take(&mut sites), true, false);
        // Per site: the ownership version at which its cell was found unsplittable.
        let mut unsplittable_at = vec![None; r.len()];
        g.grow(&mut r, &mut own, &mut unsplittable_at, until);
        g.coarse_cell_evals += r.cell_evals;
        g.coarse_moves += own.as_ref().map_or(0, Ownership::moves);
        sites = r.sites;
    }
    g.level = 0;
    g.fine = None;
    let (mut r, mut own) = g.open(field, sites, owned, coarse);
    let mut unsplittable_at = vec![None; r.len()];
    g.grow(&mut r, &mut own, &mut unsplittable_at, p.n);
    r.coarse = false;
    if p.cancelled() {
        return (r, serde_json::Map::new());
    }
    let (polish_iters, mut converged) = r.polish(theta, p.max_iterations);
    let revival = revive_empty_cells(&mut r, norm, theta, p.max_iterations);
    converged &= revival.converged;
    let final_max_weight = g.max_weight(&r, &None);
    if let Some(last) = g.history.last_mut() {
        last.max_weight = final_max_weight;
        last.max_decentration_deg = r.max_decentration().to_degrees();
        last.steering_level = 0;
    }
    let mut stats = serde_json::Map::new();
    stats.insert("local_rounds".into(), json!(g.local_rounds));
    stats.insert("final_global_iterations".into(), json!(polish_iters + revival.rounds));
    stats.insert("converged".into(), json!(converged));
    stats.insert("dominated_splits".into(), json!(g.dominated_splits));
    stats.insert("revived_empty_cells".into(), json!(revival.revived));
    stats.insert(
        "unsplittable_cells".into(),
        json!(r.cells.iter().filter(|c| !splittable(c)).count()),
    );
    stats.insert("cell_evaluations".into(), json!(r.cell_evals + g.coarse_cell_evals));
    stats.insert("ownership_moves".into(), json!(own.as_ref().map_or(0, Ownership::moves) + g.coarse_moves));
    stats.insert("steering_levels".into(), json!(start_level));
    (r, stats)
}

pub(crate) fn build_incremental(field: &PixelField, p: &BuildParams, progress: Option<&(dyn Fn(Progress) + Sync)>) -> Result<BuildOutput> {
    let mut history = Vec::new();
    let (r, extra) = relax_incremental(field, p, progress, &mut history);
    if p.cancelled() {
        return Err(crate::Error::Cancelled);
    }
    let mut stats = rule_stats(field, &r.cells, &r.decentration);
    stats.extend(extra);
    let rule = make_rule(&r.sites, &r.cells);
    Ok(BuildOutput { rules: assemble(field, p, vec![rule], None, stats), history })
}
