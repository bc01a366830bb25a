//! A uniform 3-D grid over the sites' unit vectors, answering "all sites within angle ρ of
//! a direction" by scanning the grid cells that meet the ball of chord radius 2 sin(ρ/2).

use crate::sphere::Vec3;

pub(crate) struct SiteGrid {
    g: usize,
    cells: Vec<Vec<u32>>,
    /// Number of sites the grid resolution was chosen for.
    sized_for: usize,
}

impl SiteGrid {
    /// A grid holding `sites`, sized for them (≈2 per occupied cell); [`SiteGrid::too_coarse_for`]
    /// says when to rebuild it as sites are added.
    pub fn new(sites: &[Vec3]) -> Self {
        let n = sites.len().max(1);
        let g = ((n as f64 / (2.0 * std::f64::consts::PI)).sqrt().ceil() as usize).clamp(1, 96);
        let mut grid = SiteGrid { g, cells: vec![Vec::new(); g * g * g], sized_for: n };
        for (i, &d) in sites.iter().enumerate() {
            grid.insert(i as u32, d);
        }
        grid
    }

    /// True when the grid has become too coarse for `n` sites.
    pub fn too_coarse_for(&self, n: usize) -> bool {
        n > 2 * self.sized_for && self.g < 96
    }

    #[inline]
    fn coord(&self, v: f64) -> usize {
        (((v + 1.0) * 0.5 * self.g as f64) as isize).clamp(0, self.g as isize - 1) as usize
    }

    #[inline]
    fn index(&self, d: Vec3) -> usize {
        (self.coord(d.x) * self.g + self.coord(d.y)) * self.g + self.coord(d.z)
    }

    pub fn insert(&mut self, i: u32, d: Vec3) {
        let k = self.index(d);
        self.cells[k].push(i);
    }

    pub fn remove(&mut self, i: u32, d: Vec3) {
        let k = self.index(d);
        let cell = &mut self.cells[k];
        if let Some(p) = cell.iter().position(|&j| j == i) {
            cell.swap_remove(p);
        } else {
            debug_assert!(false, "site {i} not found in its grid cell");
        }
    }

    pub fn relocate(&mut self, i: u32, from: Vec3, to: Vec3) {
        if self.index(from) != self.index(to) {
            self.remove(i, from);
            self.insert(i, to);
        }
    }

    /// Appends to `out` every site `j != skip` with `angle(sites[j], center) <= rho`.
    pub fn query(&self, sites: &[Vec3], center: Vec3, rho: f64, skip: u32, out: &mut Vec<u32>) {
        let min_cos = rho.min(std::f64::consts::PI).cos();
        if rho >= 1.2 {
            out.extend((0..sites.len() as u32).filter(|&j| j != skip && sites[j as usize].dot(center) >= min_cos));
            return;
        }
        let chord = 2.0 * (0.5 * rho).sin();
        let lo = |v: f64| self.coord(v - chord);
        let hi = |v: f64| self.coord(v + chord);
        for ix in lo(center.x)..=hi(center.x) {
            for iy in lo(center.y)..=hi(center.y) {
                for iz in lo(center.z)..=hi(center.z) {
                    for &j in &self.cells[(ix * self.g + iy) * self.g + iz] {
                        if j != skip && sites[j as usize].dot(center) >= min_cos {
                            out.push(j);
                        }
                    }
                }
            }
        }
    }
}
