//! The balanced method: compact emitters separated ([`crate::construct::emitters`]), the
//! rest of the map divided into equal-energy, compact power cells — capacity-constrained
//! Lloyd relaxation (Balzer, Schlömer & Deussen 2009, "Capacity-constrained point
//! distributions", SIGGRAPH; de Goes et al. 2012, "Blue noise through optimal transport",
//! SIGGRAPH Asia) on the exact power-diagram engine ([`crate::construct::power`]).
//!
//! [`Method::Balanced`]:
//! 1. Emitters get a light each, at their exact centroid with their exact energy; so does
//!    every remaining pixel heavier than [`SINGLE_PIXEL_FRACTION`] of the water-filled equal
//!    share ([`crate::construct::emitters::heavy_pixels`]: a cell holding a pixel heavier
//!    than the share could not be equal unless it were that pixel alone, and cells of a few
//!    pixels of a fifth of the share or more cannot be matched to the 10% target).
//! 2. The remaining `K = N − E` lights start at median cut's light directions on the map
//!    with those pixels taken out.
//! 3. Up to [`LLOYD_ROUNDS`] rounds (capped by `max_iterations`): [`STEPS_PER_ROUND`] damped
//!    Newton steps on the offsets ψ towards equal cells (the water-filled share `ν ≈ R/K` of
//!    the remaining energy `R`; [`crate::construct::power::solve`]), each step halved at most
//!    [`ROUND_HALVINGS`] times, ψ warm-started from the previous round, then every site moved
//!    to its cell's ‖L‖-weighted centroid; the rounds stop early once no site moves more than
//!    θ_T (the Voronoi methods' threshold). Then up to [`POLISH_STEPS`] steps with the sites
//!    held still, from the last round's diagram, or, where the rounds did not converge, from
//!    the most nearly equal one seen (largest cell against the share: a round can unbalance
//!    the cells more than the next solve repairs); the more nearly equal is kept. Last,
//!    where pixel granularity stalled Newton, the cells exchange boundary pixels through a
//!    pixel-exact line search on each offset ([`exchange`]).
//! 4. Every power cell's light sits at the cell's exact ‖L‖-weighted centroid with the
//!    cell's exact `∫ L dω` (as median cut's lights do), and records the cell by its site
//!    (`power_site`, when it is not the centroid) and offset: the rule is exact whether or
//!    not the relaxation converged; convergence only decides how equal and how compact the
//!    cells are (`power_max_weight_ratio`, `max_centroid_shift_deg` between sites and
//!    centroids).
//!
//! [`Method::BalancedInterleaved`]: `M` such rules (§4.2's idea for banding): rule 0 as
//! above, rule `j ≥ 1` from rule 0's initial directions each perturbed uniformly in a cone
//! of the radius of a cell of area 4π/K (seeded by `seed` and `j`), relaxed on its own
//! (the rules share the emitters). The composite rule of all `M·N` lights is the
//! equal-energy power diagram of all `M·K` sites (one solve, sites not moved) plus the
//! emitters once: the copies of an emitter in rules `j ≥ 1` have weight 0 and own no pixel.

pub mod exchange;

use crate::construct::emitters::{cell_radius_rad, find_emitters, heavy_pixels, without_emitters, Emitter, Separation};
use crate::construct::output::{cone_angles_deg, method_of, source_of, weight_stats};
use crate::construct::power::{equal_share, pixel_owners, solve_offsets, solve_offsets_halving, PowerCells, PowerSites};
use crate::construct::voronoi::pyramid::{Moments, PixelField};
use crate::construct::{check_counts, check_finite_total, BuildOutput, BuildParams, Method};
use crate::envmap::EnvMap;
use crate::error::Result;
use crate::random::Pcg32;
use crate::rule::{Light, Rule, RuleSet};
use crate::sphere::{angle_between, sample_cone_uniform, Vec3};
use serde_json::json;

/// Relative tolerance on every power cell's energy: `|μ_i − R/K| ≤ 0.5% · R/K`.
pub const BALANCE_TOLERANCE: f64 = 0.005;

/// Pixels heavier than this fraction of the water-filled share become cells of their own
/// ([`heavy_pixels`]). At 1, only the pixels a cell could not hold and still be equal. A
/// smaller fraction makes the cells more nearly equal near a sun's halo or a lamp (power
/// ratio at N = 256, with the exchange: rooitou_park 1.32 → 1.075, studio_small_03
/// 1.48 → 1.03, empty_warehouse_01 1.37 → 1.19 at 0.2) but puts the halo's pixels on
/// lights of their own, and the shadowed renders say that is worse: rooitou_park K = 64
/// (`envquad bench --quality`, docs/results/shadowed.md) 0.0147 at 0.2 against 0.0110 at 1,
/// mean bias −0.50% against −0.08%; no other map's render changes at K ≤ 64. The renders
/// decide (issue 24), so 1.
pub const SINGLE_PIXEL_FRACTION: f64 = 1.0;

/// Newton steps per Lloyd round while the sites still move.
pub const STEPS_PER_ROUND: usize = 2;

/// Halvings of a Newton step in a Lloyd round at most (the polish takes the solver's own,
/// 10): a round needs only approximate offsets, as its sites move next, and a line search
/// that runs out at pixel granularity costs a power diagram per halving. N = 256 on the
/// shared 1k maps, with the exchange (2026-12-22): 10 halvings took 185–713 diagrams on
/// rooitou_park, studio_small_03, empty_warehouse_01, adams_place_bridge and
/// st_fagans_interior, 4 took 105–398 with the same or smaller power ratios (st_fagans
/// 1.078 → 1.053); 2 left st_fagans_interior at 1.63.
pub const ROUND_HALVINGS: usize = 4;

/// Newton steps of the final solve, sites held still (and of the composite's solve).
pub const POLISH_STEPS: usize = 30;

/// Lloyd rounds at most (fewer when `max_iterations` is smaller, or once no site moves more
/// than θ_T); a round that leaves the cells unequal is still a correct rule, as the lights
/// sit at their cells' exact centroids with their exact energies.
pub const LLOYD_ROUNDS: usize = 30;


/// The Jacobian's band, in pixels across a boundary between typical neighbours.
const BAND_PIXELS: f64 = 2.0;

/// What one relaxation did.
#[derive(Clone, Copy, Debug, Default)]
struct RelaxReport {
    rounds: usize,
    evaluations: usize,
    max_rel_error: f64,
    max_shift_rad: f64,
    empty_cells: usize,
}

/// The boundary bands for `k` cells on `field`: `(h, band_rad)` — [`BAND_PIXELS`] pixels of
/// angle across every boundary (`band_rad`), and the gap band `h` that bounds it, that of
/// sites [`BAND_SPREAD`] typical cell diameters apart (farther pairs get a narrower band).
fn band(field: &PixelField, k: usize) -> (f64, f64) {
    let pixels = (field.map().width() * field.map().height()) as f64;
    let pixel_rad = (4.0 * std::f64::consts::PI / pixels).sqrt();
    let band_rad = BAND_PIXELS * pixel_rad;
    (band_rad * 2.0 * (BAND_SPREAD * cell_radius_rad(k)).min(std::f64::consts::FRAC_PI_2).sin(), band_rad)
}

/// See [`band`].
const BAND_SPREAD: f64 = 4.0;

/// A power diagram the relaxation went through, kept when it is the most nearly equal.
struct Diagram {
    largest_cell: f64,
    sites: Vec<Vec3>,
    offsets: Vec<f64>,
    cells: PowerCells,
}

/// Capacity-constrained Lloyd from `dirs`: up to [`LLOYD_ROUNDS`] rounds (capped by
/// `max_iterations`) of [`STEPS_PER_ROUND`] Newton steps on the offsets (each halved at most
/// [`ROUND_HALVINGS`] times) and a move of every site to its cell's centroid, stopping once
/// no site moves more than θ_T; then up to [`POLISH_STEPS`] steps with the sites held still,
/// from the last round's diagram, or where the rounds did not converge from the most
/// nearly equal one a round saw. The more nearly equal of the polished diagram and that
/// one is kept, and its cells exchange boundary pixels exactly ([`exchange::refine`]).
/// Returns the final sites, offsets and cells.
///
/// Polishing the last round's diagram where the rounds did not converge (N = 256): its
/// solve could stall after one step (adams_place_bridge: a cell of 14
/// shares), leaving the best round's unpolished diagram, power ratio adams_place_bridge
/// 1.19, empty_warehouse_01 1.38, studio_small_03 1.11; polishing the best gives 1.06,
/// 1.19, 1.03. Where they converged, polishing the best (an earlier round) took more
/// diagrams for the same ratio (venice_sunset 74 → 241).
fn relax(field: &PixelField, mut dirs: Vec<Vec3>, p: &BuildParams) -> (Vec<Vec3>, Vec<f64>, PowerCells, RelaxReport) {
    let k = dirs.len();
    let share = equal_share(field, k);
    let (h, h_rad) = band(field, k);
    let theta = p.threshold_rad();
    let mut psi = vec![0.0; k];
    let mut rep = RelaxReport::default();
    let rounds = p.max_iterations.clamp(1, LLOYD_ROUNDS);
    // The most nearly equal diagram seen (largest cell / share): a round can unbalance the
    // cells more than the next solve repairs, and the rule keeps the best one.
    let worst_cell = |pc: &PowerCells| pc.cells.iter().map(|c| c.mass).fold(0.0, f64::max);
    let mut best: Option<Diagram> = None;
    loop {
        let (pc, sr) = solve_offsets_halving(field, &dirs, &mut psi, share, BALANCE_TOLERANCE, STEPS_PER_ROUND, h, h_rad, ROUND_HALVINGS);
        rep.rounds += 1;
        rep.evaluations += sr.evaluations;
        let cents = centroids(&pc, &dirs);
        rep.max_shift_rad = dirs.iter().zip(&cents).map(|(&a, &b)| angle_between(a, b)).fold(0.0, f64::max);
        let w = worst_cell(&pc);
        if best.as_ref().is_none_or(|b| w < b.largest_cell) {
            best = Some(Diagram { largest_cell: w, sites: dirs.clone(), offsets: psi.clone(), cells: pc });
        }
        if rep.max_shift_rad <= theta || rep.rounds >= rounds {
            break;
        }
        dirs = cents;
    }
    // The sites stay where they are; the offsets are solved to equal energies. Where the
    // rounds did not converge the last diagram can be far from equal, and a solve from there
    // can stall at once: the polish then starts from the most nearly equal diagram seen.
    let Diagram { largest_cell, sites, offsets, cells } = best.expect("at least one round");
    if rep.max_shift_rad > theta {
        (dirs, psi) = (sites.clone(), offsets.clone());
    }
    let (mut pc, sr) = solve_offsets(field, &dirs, &mut psi, share, BALANCE_TOLERANCE, POLISH_STEPS, h, h_rad);
    rep.evaluations += sr.evaluations;
    if largest_cell < worst_cell(&pc) {
        (dirs, psi, pc) = (sites, offsets, cells);
    }
    // The cells that pixel granularity left unequal exchange boundary pixels exactly.
    let (pc, ex) = exchange::refine(field, &dirs, &mut psi, share, pc, h);
    rep.evaluations += ex;
    let cents = centroids(&pc, &dirs);
    rep.max_shift_rad = dirs.iter().zip(&cents).map(|(&a, &b)| angle_between(a, b)).fold(0.0, f64::max);
    rep.empty_cells = pc.cells.iter().filter(|c| c.mass <= 0.0).count();
    rep.max_rel_error = pc.cells.iter().map(|c| (c.mass - share).abs() / share).fold(0.0, f64::max);
    (dirs, psi, pc, rep)
}

/// Each cell's normalized ‖L‖-weighted centroid; an empty cell's site stays.
fn centroids(pc: &PowerCells, sites: &[Vec3]) -> Vec<Vec3> {
    pc.cells.iter().zip(sites).map(|(c, &d)| if c.mass > 0.0 { c.mass_dir.try_normalized().unwrap_or(d) } else { d }).collect()
}

/// Takes the emitters' pixels' solid angle out of the power cells that hold them (the cells
/// were integrated on the map with those pixels black, which keeps their solid angle).
fn take_out_emitter_area(field: &PixelField, emitters: &[Emitter], dirs: &[Vec3], psi: &[f64], cells: &mut [Moments]) {
    for e in emitters {
        for &[y, x0, x1] in &e.runs {
            for x in x0..x1 {
                let Some(d) = field.direction(x as usize, y as usize) else { continue };
                let (mut best, mut best_f) = (0, f64::NEG_INFINITY);
                for (i, s) in dirs.iter().enumerate() {
                    let f = d.dot(*s) + psi[i];
                    if f > best_f {
                        best_f = f;
                        best = i;
                    }
                }
                cells[best].solid_angle_sr -= field.solid_angle_sr(x as usize, y as usize);
            }
        }
    }
}

fn emitter_light(e: &Emitter, copy: bool) -> Light {
    Light {
        direction: e.direction,
        weight_rgb: if copy { [0.0; 3] } else { e.energy_rgb },
        solid_angle_sr: if copy { 0.0 } else { e.solid_angle_sr },
        cone_angle_deg: e.radius_deg,
        power_offset: 0.0,
        power_site: None, emitter_px: Some(if copy { Vec::new() } else { e.runs.clone() }),
    }
}

/// The power cells' lights: each at its cell's exact centroid with its exact energy, the
/// cell recorded by its site (when that is not the centroid) and offset.
fn power_lights(sites: &[Vec3], psi: &[f64], cells: &[Moments]) -> Vec<Light> {
    let dirs = centroids(&PowerCells { cells: cells.to_vec(), ..Default::default() }, sites);
    let cones = cone_angles_deg(&dirs);
    dirs.iter()
        .zip(sites)
        .zip(psi)
        .zip(cells)
        .zip(cones)
        .map(|((((&d, &s), &o), c), cone)| Light { direction: d, weight_rgb: c.energy_rgb, solid_angle_sr: c.solid_angle_sr.max(0.0), cone_angle_deg: cone, power_offset: o, power_site: (s != d).then_some(s), emitter_px: None })
        .collect()
}

/// Builds a [`Method::Balanced`] or [`Method::BalancedInterleaved`] rule set.
pub(crate) fn build_balanced(map: &EnvMap, p: &BuildParams) -> Result<BuildOutput> {
    let t0 = std::time::Instant::now();
    check_finite_total(map, map.total_rgb())?;
    let (mut total_mass, mut lit, mut heaviest) = (0.0f64, 0u64, 0.0f64);
    for y in 0..map.height() {
        for x in 0..map.width() {
            let m = p.norm.of_pixel(map.image.data[y * map.width() + x], map.pixel_solid_angle_sr(x, y));
            if m > 0.0 {
                total_mass += m;
                lit += 1;
                heaviest = heaviest.max(m);
            }
        }
    }
    check_counts(map, p, total_mass, lit)?;
    let mut emitters = find_emitters(map, p.n, p.norm, Separation::EqualEnergy);
    let compact_emitters = emitters.len();
    let mut rest_map = (!emitters.is_empty()).then(|| without_emitters(map, &emitters));
    let heavy = heavy_pixels(rest_map.as_ref().unwrap_or(map), p.n - emitters.len(), p.norm, SINGLE_PIXEL_FRACTION);
    if !heavy.is_empty() {
        rest_map = Some(without_emitters(rest_map.as_ref().unwrap_or(map), &heavy));
        emitters.extend(heavy);
    }
    let rest = rest_map.as_ref().unwrap_or(map);
    let k = p.n - emitters.len();
    let field = &PixelField::new(rest, p.norm);
    let m = if p.method == Method::BalancedInterleaved { p.m } else { 1 };
    let prep_s = t0.elapsed().as_secs_f64();
    let mut stats = serde_json::Map::new();
    let mut rules = Vec::with_capacity(m);
    let mut all_sites: Vec<(Vec<Vec3>, Vec<f64>)> = Vec::new();
    let (mut evaluations, mut rounds, mut worst_err, mut worst_shift, mut worst_power_ratio) = (0usize, 0usize, 0.0f64, 0.0f64, 0.0f64);
    let mut worst_empty = 0usize;
    if k > 0 {
        let init_params = BuildParams { method: Method::MedianCut, n: k, norm: p.norm, threads: None, ..Default::default() };
        let initial: Vec<Vec3> = crate::construct::peers::regions::build_by_regions(rest, &init_params)?.rules.rules[0].lights.iter().map(|l| l.direction).collect();
        for j in 0..m {
            let start = if j == 0 {
                initial.clone()
            } else {
                let mut rng = Pcg32::new(p.seed, 1 + j as u64);
                let alpha = cell_radius_rad(k).min(std::f64::consts::FRAC_PI_2);
                initial.iter().map(|&d| sample_cone_uniform(d, alpha, rng.next_f64(), rng.next_f64())).collect()
            };
            let (dirs, psi, mut pc, rep) = relax(field, start, p);
            evaluations += rep.evaluations;
            rounds += rep.rounds;
            worst_err = worst_err.max(rep.max_rel_error);
            worst_shift = worst_shift.max(rep.max_shift_rad);
            worst_empty = worst_empty.max(rep.empty_cells);
            let bound = (field.total.mass / k as f64).max(field.total.max_pixel_mass);
            worst_power_ratio = worst_power_ratio.max(pc.cells.iter().map(|c| c.mass).fold(0.0, f64::max) / bound);
            take_out_emitter_area(field, &emitters, &dirs, &psi, &mut pc.cells);
            let mut lights: Vec<Light> = emitters.iter().map(|e| emitter_light(e, false)).collect();
            lights.extend(power_lights(&dirs, &psi, &pc.cells));
            rules.push(Rule { lights });
            all_sites.push((dirs, psi));
        }
    } else {
        rules = vec![Rule { lights: emitters.iter().map(|e| emitter_light(e, false)).collect() }; m];
    }
    let composite = (m > 1).then(|| {
        let dirs: Vec<Vec3> = all_sites.iter().flat_map(|s| s.0.iter().copied()).collect();
        let mut psi = vec![0.0; dirs.len()];
        let mut lights = Vec::with_capacity(m * p.n);
        if !dirs.is_empty() {
            let (h, h_rad) = band(field, dirs.len());
            let (mut pc, sr) = solve_offsets(field, &dirs, &mut psi, equal_share(field, dirs.len()), BALANCE_TOLERANCE, POLISH_STEPS, h, h_rad);
            evaluations += sr.evaluations;
            stats.insert("composite_max_mass_rel_error".into(), json!(sr.max_rel_error));
            take_out_emitter_area(field, &emitters, &dirs, &psi, &mut pc.cells);
            let all = power_lights(&dirs, &psi, &pc.cells);
            for j in 0..m {
                lights.extend(emitters.iter().map(|e| emitter_light(e, j > 0)));
                lights.extend(all[j * k..(j + 1) * k].iter().cloned());
            }
        } else {
            for j in 0..m {
                lights.extend(emitters.iter().map(|e| emitter_light(e, j > 0)));
            }
        }
        Rule { lights }
    });
    // Weight statistics over every light of every rule (emitters included) against the
    // usual bound, and over the power cells alone against theirs.
    let moments: Vec<Moments> = rules
        .iter()
        .flat_map(|r| r.lights.iter())
        .map(|l| Moments { energy_rgb: l.weight_rgb, mass: p.norm.of(l.weight_rgb), ..Default::default() })
        .collect();
    let mut s = weight_stats(p.norm, moments.iter().take(p.n), heaviest);
    if m > 1 {
        let worst = rules.iter().map(|r| r.lights.iter().map(|l| p.norm.of(l.weight_rgb)).fold(0.0, f64::max)).fold(0.0, f64::max);
        s.insert("max_weight".into(), json!(worst));
        s.insert("max_weight_ratio".into(), json!(worst / (total_mass / p.n as f64).max(heaviest)));
    }
    stats.extend(s);
    stats.insert("emitters".into(), json!(compact_emitters));
    stats.insert("emitter_energy_fraction".into(), json!(emitters[..compact_emitters].iter().fold(0.0, |s, e| s + e.mass) / total_mass));
    stats.insert("single_pixel_cells".into(), json!(emitters.len() - compact_emitters));
    stats.insert("single_pixel_energy_fraction".into(), json!(emitters[compact_emitters..].iter().fold(0.0, |s, e| s + e.mass) / total_mass));
    stats.insert("power_max_weight_ratio".into(), json!(worst_power_ratio));
    stats.insert("power_empty_cells".into(), json!(worst_empty));
    stats.insert("max_mass_rel_error".into(), json!(worst_err));
    stats.insert("max_centroid_shift_deg".into(), json!(worst_shift.to_degrees()));
    stats.insert("lloyd_rounds".into(), json!(rounds));
    stats.insert("power_evaluations".into(), json!(evaluations));
    stats.insert("prepare_seconds".into(), json!(prep_s));
    let mut method = method_of(p);
    method.insert("emitter_peak_fraction".into(), json!(crate::construct::emitters::EMITTER_PEAK_FRACTION));
    method.insert("emitter_compactness".into(), json!(crate::construct::emitters::EMITTER_COMPACTNESS));
    method.insert("balance_tolerance".into(), json!(BALANCE_TOLERANCE));
    let set = RuleSet { source: source_of(map), method, total_rgb: map.total_rgb(), rules, composite, residual: None, stats };
    Ok(BuildOutput { rules: set, history: Vec::new() })
}

/// The light of every pixel of `map` under a balanced `rule` (row-major, `u32::MAX` off the
/// sphere): emitter pixels belong to their emitter's light, every other pixel to the power
/// cell (sites = the other lights' [`Light::site`], offsets = their `power_offset`) that wins at
/// its centre — the partition the rule's weights were integrated over. Works for any rule:
/// one without emitters or offsets gives its Voronoi cells.
pub fn rule_pixel_owners(field: &PixelField, rule: &Rule) -> Vec<u32> {
    let map = field.map();
    let power: Vec<usize> = (0..rule.lights.len()).filter(|&i| rule.lights[i].emitter_px.is_none()).collect();
    let dirs: Vec<Vec3> = power.iter().map(|&i| rule.lights[i].site()).collect();
    let psi: Vec<f64> = power.iter().map(|&i| rule.lights[i].power_offset).collect();
    let mut owners: Vec<u32> = pixel_owners(field, PowerSites { directions: &dirs, offsets: &psi }).into_iter().map(|o| if o == u32::MAX { o } else { power[o as usize] as u32 }).collect();
    let w = map.width();
    for (i, l) in rule.lights.iter().enumerate() {
        for &[y, x0, x1] in l.emitter_px.iter().flatten() {
            owners[y as usize * w + x0 as usize..y as usize * w + x1 as usize].fill(i as u32);
        }
    }
    owners
}
