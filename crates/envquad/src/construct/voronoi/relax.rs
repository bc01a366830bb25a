//! Lloyd relaxation on the sphere (Kollig & Keller §3, steps 2–4): compute the Voronoi
//! cells of the current directions exactly, move every direction to its cell's mass
//! centroid, repeat until the largest decentration is below θ_T — globally, or only in the
//! neighbourhood of a change (after an insertion); or, on an [`Ownership`], one direction at
//! a time with the cells' sums kept exact under each move (Gauss–Seidel).

use crate::construct::voronoi::cell::{cell_shape, integrate_cell, Cell, PolygonEdges, Scratch, Shape};
use crate::construct::voronoi::pyramid::PixelField;
use crate::construct::voronoi::ownership::{Move, Ownership};
use crate::construct::voronoi::site_grid::SiteGrid;
use crate::sphere::{angle_between, Vec3};
use rayon::prelude::*;
use std::collections::BTreeSet;

/// Sites, their grid, and the last computed cell of each (lean, see [`integrate_cell`],
/// unless [`Relaxer::make_full`] completed it).
pub(crate) struct Relaxer<'f, 'm> {
    pub field: &'f PixelField<'m>,
    pub sites: Vec<Vec3>,
    pub cells: Vec<Cell>,
    /// Angle between each site (when its cell was computed) and that cell's mass centroid.
    pub decentration: Vec<f64>,
    /// Candidate radius to try first for each site.
    rho_hint: Vec<f64>,
    grid: SiteGrid,
    expected: usize,
    /// Number of cell integrations performed (for statistics).
    pub cell_evals: u64,
    /// Over-relaxation factor ω of a move: the site goes to `exp(ω log(centroid))`.
    pub over_relaxation: f64,
    /// When set, cells are integrated coarsely (nodes smaller than a sixteenth of the cell
    /// radius are not opened): cheap, approximate cells to steer intermediate steps. Final
    /// weights and the convergence test always use exact cells.
    pub coarse: bool,
    planes_buf: Vec<u32>,
    /// The polygons of a move's old and new cell (see [`Move::Moved`]).
    poly_bufs: (PolygonEdges, PolygonEdges),
    /// Sites whose owned cell — its sums or its decentration — changed, appended by
    /// [`Relaxer::move_owned`] and [`Relaxer::insert_owned`] when set (`Some`): what the
    /// incremental scheme's `Leaders` must look at again. Repeats are not removed.
    pub owned_log: Option<Vec<u32>>,
}

/// The mass centroid of a cell (§3: "the average of these closest points"), or `None` for a
/// cell without mass.
pub(crate) fn centroid(cell: &Cell) -> Option<Vec3> {
    if cell.m.mass > 0.0 {
        cell.m.mass_dir.try_normalized()
    } else {
        None
    }
}

impl<'f, 'm> Relaxer<'f, 'm> {
    pub fn new(field: &'f PixelField<'m>, sites: Vec<Vec3>, expected: usize) -> Self {
        let n = sites.len();
        let grid = SiteGrid::new(&sites);
        let rho0 = initial_rho(n.max(1));
        Relaxer { field, sites, cells: vec![Cell::default(); n], decentration: vec![0.0; n], rho_hint: vec![rho0; n], grid, expected, cell_evals: 0, over_relaxation: 1.0, coarse: false, planes_buf: Vec::new(), poly_bufs: Default::default(), owned_log: None }
    }

    pub fn len(&self) -> usize {
        self.sites.len()
    }

    /// Adds a site next to site `parent`, whose candidate radius it starts from.
    pub fn push_near(&mut self, d: Vec3, parent: usize) -> usize {
        self.push(d, self.rho_hint[parent])
    }

    /// Adds a site; its first candidate radius is `rho_hint`.
    pub fn push(&mut self, d: Vec3, rho_hint: f64) -> usize {
        let i = self.sites.len();
        self.sites.push(d);
        self.cells.push(Cell::default());
        self.decentration.push(0.0);
        self.rho_hint.push(rho_hint);
        if self.grid.too_coarse_for(self.sites.len()) {
            self.grid = SiteGrid::new(&self.sites);
        } else {
            self.grid.insert(i as u32, d);
        }
        i
    }

    /// Moves site `i` to `to`.
    pub fn relocate(&mut self, i: usize, to: Vec3) {
        let from = self.sites[i];
        self.grid.relocate(i as u32, from, to);
        self.sites[i] = to;
        self.rho_hint[i] += angle_between(from, to);
    }

    /// Runs `f(candidates, half_rho, scratch)` on the sites within a growing radius `ρ` of
    /// site `i` (the nearest [`SORTED_CANDIDATES`] first, by distance; `half_rho = None` once
    /// they are all other sites) until it returns a result; `f` returns `None` when the cell
    /// reaches beyond `ρ/2`.
    fn with_candidates<R>(&self, i: usize, bufs: &mut Buffers, mut f: impl FnMut(&[u32], Option<f64>, &mut Scratch) -> Option<R>) -> R {
        let Buffers { scratch, cand, keyed } = bufs;
        let mut rho = self.rho_hint[i].max(1e-6);
        let s = self.sites[i];
        loop {
            let complete = rho >= 2.8;
            cand.clear();
            if complete {
                cand.extend((0..self.sites.len() as u32).filter(|&j| j as usize != i));
            } else {
                self.grid.query(&self.sites, s, rho, i as u32, cand);
            }
            // Nearest first: the polygon shrinks fastest and exclusions are found early. Only
            // the nearest `SORTED_CANDIDATES` are ordered: they give the cell's polygon (or
            // nearly), whose reach then rules out the rest with one dot product each
            // (`polygon::reach_cos`), so ordering those would be wasted — a large cell has
            // hundreds of candidates.
            keyed.clear();
            keyed.extend(cand.iter().map(|&j| (-self.sites[j as usize].dot(s), j)));
            let nearer = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
            if keyed.len() > SORTED_CANDIDATES {
                keyed.select_nth_unstable_by(SORTED_CANDIDATES, nearer);
                keyed[..SORTED_CANDIDATES].sort_unstable_by(nearer);
            } else {
                keyed.sort_unstable_by(nearer);
            }
            cand.clear();
            cand.extend(keyed.iter().map(|k| k.1));
            let half_rho = if complete { None } else { Some(0.5 * rho - 1e-7) };
            if let Some(r) = f(cand, half_rho, scratch) {
                return r;
            }
            rho = (rho * 2.0).min(std::f64::consts::PI);
        }
    }

    /// The exact cell of site `i` for the current sites, and the candidate radius to try
    /// first next time.
    fn compute_one(&self, i: usize, full: bool, bufs: &mut Buffers) -> (Cell, f64) {
        // Coarse nodes: at most 1/12 of the radius of a cap of area 4π/n, and 1/50 of a
        // mean cell's mass at the target N. Both depend only on the configuration, so a
        // recomputation of an unchanged cell gives the same cell.
        let coarse = if self.coarse {
            let r = (4.0 / self.sites.len() as f64).sqrt() / 12.0;
            (r.min(std::f64::consts::FRAC_PI_2).cos(), 0.02 * self.field.total.mass / self.expected.max(1) as f64)
        } else {
            (2.0, 0.0)
        };
        // Exact cells are lean unless `full`: a Lloyd step, the weights, the output and the
        // choice of the cell to split read no radiance-weighted moments; only placing a split
        // does ([`Relaxer::make_full`]). Coarse cells are full (see `incremental`'s `open`).
        let cell = if full || self.coarse { self.integrate_on::<true>(self.field, i, coarse, bufs) } else { self.integrate_on::<false>(self.field, i, coarse, bufs) };
        let rho = next_rho(cell.radius_cos);
        (cell, rho)
    }

    /// Site `i`'s cell on `field` ([`integrate_cell`] with `coarse`, full or lean), its
    /// candidates found around it.
    fn integrate_on<const FULL: bool>(&self, field: &PixelField, i: usize, coarse: (f64, f64), bufs: &mut Buffers) -> Cell {
        self.with_candidates(i, bufs, |cand, half_rho, scratch| integrate_cell::<FULL>(field, &self.sites, i as u32, cand, half_rho, coarse, scratch))
    }

    /// Moves site `i` to `to` next to site `parent`, whose candidate radius it takes: for a
    /// site moved far, as an empty cell's is when it is reused for a split
    /// (`incremental::revive_empty_cells`).
    pub fn relocate_near(&mut self, i: usize, to: Vec3, parent: usize) {
        self.relocate(i, to);
        self.rho_hint[i] = self.rho_hint[parent];
    }

    /// Recomputes site `i`'s exact cell with every moment: the same cell (the same bits in
    /// every sum a lean one has, see [`integrate_cell`]) plus the radiance-weighted moments
    /// that place a split ([`crate::construct::kollig_keller::incremental::split_directions`]). A coarse cell already
    /// has them and is left as it is.
    pub fn make_full(&mut self, i: usize) {
        if !self.coarse {
            self.compute_cells(&[i], true);
        }
    }

    /// The polygon of site `i`'s cell for the current sites: a cap holding it and its
    /// bounding bisectors (see [`cell_shape`]), and its edges in `poly` when asked for (empty
    /// without a polygon); updates the site's candidate radius.
    fn shape(&mut self, i: usize, planes: &mut Vec<u32>, poly: Option<&mut PolygonEdges>) -> Shape {
        let shape = BUFFERS.with(|b| {
            let bufs = &mut *b.borrow_mut();
            let shape = self.with_candidates(i, bufs, |cand, half_rho, scratch| cell_shape(&self.sites, i as u32, cand, half_rho, scratch));
            planes.clear();
            planes.extend_from_slice(&bufs.scratch.planes);
            if let Some(poly) = poly {
                bufs.scratch.polygon_edges(Some(&shape), poly);
            }
            shape
        });
        if let Some(c) = shape.poly_radius_cos {
            self.rho_hint[i] = next_rho(c);
        }
        shape
    }

    /// Recomputes the cells of `which` (in parallel), updating decentrations.
    pub fn compute(&mut self, which: &[usize]) {
        self.compute_cells(which, false);
    }

    /// [`Relaxer::compute`], with every moment when `full`.
    fn compute_cells(&mut self, which: &[usize], full: bool) {
        let one = |i: usize| BUFFERS.with(|b| self.compute_one(i, full, &mut b.borrow_mut()));
        let results: Vec<(Cell, f64)> = if which.len() >= 2 { which.par_iter().map(|&i| one(i)).collect() } else { which.iter().map(|&i| one(i)).collect() };
        self.cell_evals += which.len() as u64;
        for (&i, (cell, rho)) in which.iter().zip(results) {
            self.decentration[i] = centroid(&cell).map_or(0.0, |c| angle_between(self.sites[i], c));
            self.cells[i] = cell;
            self.rho_hint[i] = rho;
        }
    }

    /// Site `i`'s exact cell for the current sites on another map of the sphere, `field` (the
    /// map a halving that `self` steers on was made from).
    pub fn cell_on(&mut self, field: &PixelField, i: usize) -> Cell {
        self.cell_evals += 1;
        BUFFERS.with(|b| self.integrate_on::<true>(field, i, (2.0, 0.0), &mut b.borrow_mut()))
    }

    pub fn compute_all(&mut self) {
        let all: Vec<usize> = (0..self.len()).collect();
        self.compute(&all);
    }

    pub fn max_decentration(&self) -> f64 {
        self.decentration.iter().copied().fold(0.0, f64::max)
    }

    /// Where a Lloyd step takes site `i` whose cell's centroid is `c`: to `c`, or over-relaxed
    /// to `exp(ω log(c))` ([`Relaxer::over_relaxation`]).
    fn step_towards(&self, i: usize, c: Vec3) -> Vec3 {
        let (s, omega) = (self.sites[i], self.over_relaxation);
        if omega == 1.0 {
            c
        } else {
            crate::sphere::exp_map(s, crate::sphere::log_map(s, c) * omega)
        }
    }

    /// Moves every site of `which` whose decentration exceeds `threshold` to its centroid;
    /// returns the moved ones.
    pub fn move_to_centroids(&mut self, which: &[usize], threshold: f64) -> Vec<usize> {
        let mut moved = Vec::new();
        for &i in which {
            if self.decentration[i] > threshold {
                if let Some(c) = centroid(&self.cells[i]) {
                    let to = self.step_towards(i, c);
                    self.relocate(i, to);
                    moved.push(i);
                }
            }
        }
        moved
    }

    /// Global Lloyd iterations until every decentration is ≤ `threshold` or `max_iter`
    /// moves were made. On return every cell is exact for the final sites. Returns
    /// `(moves made, converged)`.
    pub fn relax_global(&mut self, threshold: f64, max_iter: usize) -> (usize, bool) {
        let all: Vec<usize> = (0..self.len()).collect();
        let mut iters = 0;
        loop {
            self.compute(&all);
            if self.max_decentration() <= threshold {
                return (iters, true);
            }
            if iters >= max_iter {
                return (iters, false);
            }
            self.move_to_centroids(&all, threshold);
            iters += 1;
        }
    }

    /// Lloyd iterations restricted to the neighbourhood of `seeds`: recompute the dirty
    /// cells, move those decentred by more than `threshold`, mark their neighbours dirty,
    /// until nothing moves (or `max_rounds`). Returns the number of rounds and whether it
    /// converged — then every cell not recomputed had no neighbour move since it was last
    /// computed, so every stored decentration is exact and at most `threshold`.
    pub fn relax_local(&mut self, seeds: &[usize], threshold: f64, max_rounds: usize) -> (usize, bool) {
        let mut dirty: BTreeSet<usize> = seeds.iter().copied().collect();
        for &i in seeds {
            dirty.extend(self.cells[i].binding.iter().map(|&j| j as usize));
        }
        let mut moved_prev: Vec<usize> = seeds.to_vec();
        let mut rounds = 0;
        while !dirty.is_empty() && rounds < max_rounds {
            let which: Vec<usize> = dirty.iter().copied().collect();
            self.compute(&which);
            rounds += 1;
            let mut next: BTreeSet<usize> = BTreeSet::new();
            // Sites that moved last round may have new neighbours whose cells shrank.
            for &i in &moved_prev {
                next.extend(self.cells[i].binding.iter().map(|&j| j as usize).filter(|j| !dirty.contains(j)));
            }
            let moved = self.move_to_centroids(&which, threshold);
            for &i in &moved {
                next.insert(i);
                next.extend(self.cells[i].binding.iter().map(|&j| j as usize));
            }
            moved_prev = moved;
            dirty = next;
        }
        (rounds, dirty.is_empty())
    }

    /// The final, exact pass: recomputes every cell and relaxes the neighbourhoods of any
    /// decentred by more than `threshold` ([`Relaxer::relax_local`]). Returns its rounds and
    /// whether every decentration is now at most `threshold`.
    pub fn polish(&mut self, threshold: f64, max_rounds: usize) -> (usize, bool) {
        self.compute_all();
        let bad: Vec<usize> = (0..self.len()).filter(|&i| self.decentration[i] > threshold).collect();
        if bad.is_empty() {
            return (0, true);
        }
        self.relax_local(&bad, threshold, max_rounds)
    }

    /// Decentration of site `i` by the moments of `own`.
    fn owned_decentration(&self, own: &Ownership, i: usize) -> f64 {
        own.moments[i].centroid().map_or(0.0, |c| angle_between(self.sites[i], c))
    }

    /// Moves site `i` to `to`, keeping `own` exact; the sites whose moments changed are
    /// appended to `changed`, and their decentrations updated.
    pub fn move_owned(&mut self, own: &mut Ownership, i: usize, to: Vec3, changed: &mut Vec<u32>) {
        let mut old_planes = std::mem::take(&mut self.planes_buf);
        let (mut old_poly, mut new_poly) = std::mem::take(&mut self.poly_bufs);
        let flat = own.is_flat();
        let old = self.shape(i, &mut old_planes, flat.then_some(&mut old_poly));
        let from = self.sites[i];
        self.relocate(i, to);
        // The new cell is not clipped on the pyramid (see `Move::Moved`): the old neighbours'
        // bisectors prune as well — the new polygon cost 13% of the time at N = 3000 and
        // changed nothing. A flat scan needs a cap holding it and a polygon holding it
        // (`Relaxer::bound_among`).
        new_poly.clear();
        let new_bound = if flat {
            let reach = old.poly_radius_cos.map_or(std::f64::consts::FRAC_PI_2, |c| c.clamp(-1.0, 1.0).acos()) + angle_between(from, to);
            self.bound_among(i, &old_planes, reach, &mut new_poly)
        } else {
            None
        };
        let mv = Move::Moved { site: i as u32, from, old_planes: &old_planes, old_bound: old.bound, new_bound, old_poly: &old_poly, new_poly: &new_poly };
        own.apply(self.field, &self.sites, &mv, changed);
        self.planes_buf = old_planes;
        self.poly_bufs = (old_poly, new_poly);
        self.settle_owned(own, i, changed);
    }

    /// After a move or an insertion of site `i` on `own` that changed the sums of `changed`:
    /// their decentrations and `i`'s, and the log ([`Relaxer::owned_log`]).
    fn settle_owned(&mut self, own: &Ownership, i: usize, changed: &[u32]) {
        self.update_owned(own, changed);
        self.decentration[i] = self.owned_decentration(own, i);
        if let Some(log) = &mut self.owned_log {
            log.push(i as u32);
            log.extend_from_slice(changed);
        }
    }

    /// A cap holding site `i`'s cell: the cap of its polygon among `planes` alone (a region
    /// holding the cell, as every site's bisector bounds it) when that polygon lies within
    /// about `reach` of the site, else of its polygon among all sites; that polygon's edges go
    /// to `poly` (empty without one).
    fn bound_among(&mut self, i: usize, planes: &[u32], reach: f64, poly: &mut PolygonEdges) -> Option<crate::construct::voronoi::cell::Cap> {
        let half = (2.0 * reach).min(std::f64::consts::FRAC_PI_2 - 1e-3);
        let quick = BUFFERS.with(|b| {
            let scratch = &mut b.borrow_mut().scratch;
            let shape = cell_shape(&self.sites, i as u32, planes, Some(half), scratch);
            scratch.polygon_edges(shape.as_ref(), poly);
            shape
        });
        match quick {
            Some(shape) => shape.bound,
            None => {
                let mut all = Vec::new();
                self.shape(i, &mut all, Some(poly)).bound
            }
        }
    }

    /// Adds a site at `d` next to `parent`, keeping `own` exact (see [`Relaxer::move_owned`]).
    pub fn insert_owned(&mut self, own: &mut Ownership, d: Vec3, parent: usize, changed: &mut Vec<u32>) -> usize {
        let j = self.push_near(d, parent);
        own.push();
        let mut planes = std::mem::take(&mut self.planes_buf);
        let new = self.shape(j, &mut planes, None);
        let mv = Move::Inserted { site: j as u32, planes: &planes, bound: new.bound };
        own.apply(self.field, &self.sites, &mv, changed);
        self.planes_buf = planes;
        self.settle_owned(own, j, changed);
        j
    }

    /// Recomputes the decentrations of `changed` from `own`.
    pub fn update_owned(&mut self, own: &Ownership, changed: &[u32]) {
        for &c in changed {
            self.decentration[c as usize] = self.owned_decentration(own, c as usize);
        }
    }

    /// Lloyd steps on the cells of `own`, one site at a time (Gauss–Seidel): every site of
    /// `touched` decentred by more than `threshold` moves (over-relaxed by
    /// [`Relaxer::over_relaxation`]) in index order; the sites whose cells that changed are
    /// looked at in the next round, until none is decentred (or `max_rounds`). Returns the
    /// rounds and whether it converged.
    pub fn relax_owned(&mut self, own: &mut Ownership, touched: &[u32], threshold: f64, max_rounds: usize) -> (usize, bool) {
        let mut pending: BTreeSet<u32> = touched.iter().copied().collect();
        let mut changed = Vec::new();
        let mut rounds = 0;
        loop {
            let which: Vec<usize> = pending.iter().map(|&i| i as usize).filter(|&i| self.decentration[i] > threshold).collect();
            pending.clear();
            if which.is_empty() {
                return (rounds, true);
            }
            if rounds >= max_rounds {
                return (rounds, false);
            }
            rounds += 1;
            for i in which {
                // Earlier moves of this round may have centred it already.
                if self.decentration[i] <= threshold {
                    continue;
                }
                let Some(c) = own.moments[i].centroid() else { continue };
                let to = self.step_towards(i, c);
                changed.clear();
                self.move_owned(own, i, to, &mut changed);
                pending.extend(changed.iter().copied());
                pending.insert(i as u32);
            }
        }
    }
}

/// The candidate radius to try first for a cell whose farthest point is at `acos(radius_cos)`:
/// half of it must cover the cell the next time it is computed, after its neighbours moved.
/// With 15% to spare, 84% of the cells at N = 3000 (st_fagans_interior) needed a second,
/// doubled search; with 50%, 3% do, and the candidates searched and clipped fall from 57 to 25
/// a cell (−10% instructions).
fn next_rho(radius_cos: f64) -> f64 {
    2.0 * radius_cos.clamp(-1.0, 1.0).acos() * 1.5 + 1e-5
}

/// How many of a cell's candidates, nearest first, are clipped in order of distance (see
/// `Relaxer::with_candidates`).
const SORTED_CANDIDATES: usize = 12;

/// Per-thread buffers of a cell computation.
#[derive(Default)]
struct Buffers {
    scratch: Scratch,
    cand: Vec<u32>,
    keyed: Vec<(f64, u32)>,
}

thread_local! {
    static BUFFERS: std::cell::RefCell<Buffers> = Default::default();
}

/// A first candidate radius for `n` sites: about three times the radius of a cell of area 4π/n.
pub(crate) fn initial_rho(n: usize) -> f64 {
    (3.0 * (4.0 / n as f64).sqrt()).min(std::f64::consts::PI)
}

/// The exact Voronoi cells of `sites` over `field` (for evaluation: no relaxation).
pub(crate) fn exact_cells(field: &PixelField, sites: &[Vec3]) -> Vec<Cell> {
    let mut r = Relaxer::new(field, sites.to_vec(), sites.len());
    r.compute_all();
    r.cells
}
