//! Horizontal (4:3) and vertical (3:4) cube crosses.
//!
//! Both unfold the cube around the forward face −Z (Debevec's light-probe frame: "the
//! −z (forward) axis", +Y up, +X right; Light Probe Image Gallery, debevec.org/Probes, which
//! also distributes its probes as vertical crosses made with HDR Shop). Each face image has
//! exactly the orientation of the corresponding OpenEXR strip face (see `cube.rs`): the
//! undistorted view from the centre, +Y up on the side faces. Columns and rows are in
//! face-size units, row 0 at the top:
//!
//! ```text
//! horizontal cross (4 × 3)        vertical cross (3 × 4)
//!      . +Y  .  .                      . +Y  .
//!     −X −Z +X +Z                     −X −Z +X
//!      . −Y  .  .                      . −Y  .
//!                                      . +Z  .     (+Z rotated by 180°)
//! ```
//!
//! The horizontal cross is the common "+Y above, −X −Z +X +Z" layout (e.g. the Photoshop
//! cube-map cross documented for Nintendo's NW4C tools: "+Y / −X −Z +X +Z / −Y" with face
//! right vectors +Z, −Z, +X, −X for +X, −X, −Z, +Z — the same as OpenEXR's). In the vertical
//! cross the back face hangs below −Y upside down, as in HDR Shop's vertical-cross light
//! probes: rotated by 180° its top edge meets −Y's bottom edge and its bottom edge wraps to
//! +Y's top edge. All edges shared by adjacent cells are continuous on the sphere
//! (tested below).
//!
//! Note: in a DirectX/OpenGL-style left-handed description the same vertical cross is
//! often described with "+Z in the centre and −Z upside down at the bottom"; in envquad's
//! right-handed, +Y-up frame with −Z forward the centre is −Z and the bottom face is +Z.
//! A map made for the other convention differs by a 180° turn about +Y (`--rotate 180`).

use super::cube::{CubeLayout, FaceCell};

const fn cell(col: usize, row: usize) -> FaceCell {
    FaceCell { col, row, rotated_180: false }
}

/// The horizontal cross, cells indexed by face in OpenEXR order +X, −X, +Y, −Y, +Z, −Z.
pub(crate) const HORIZONTAL: CubeLayout = CubeLayout { cols: 4, rows: 3, cells: [cell(2, 1), cell(0, 1), cell(1, 0), cell(1, 2), cell(3, 1), cell(1, 1)] };

/// The vertical cross, cells indexed by face in OpenEXR order; +Z is rotated by 180°.
pub(crate) const VERTICAL: CubeLayout = CubeLayout {
    cols: 3,
    rows: 4,
    cells: [cell(2, 1), cell(0, 1), cell(1, 0), cell(1, 2), FaceCell { col: 1, row: 3, rotated_180: true }, cell(1, 1)],
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envmap::Projection;

    /// Points just either side of every edge shared by two occupied cells map to nearly
    /// the same direction: the unfolding is continuous.
    fn check_continuous(p: Projection, layout: &CubeLayout) {
        let sof = 64usize;
        let (w, h) = (layout.cols * sof, layout.rows * sof);
        p.check_size(w, h, "cross").unwrap();
        let eps = 1e-6;
        let mut shared_edges = 0;
        for row in 0..layout.rows {
            for col in 0..layout.cols {
                if layout.face_at(col, row).is_none() {
                    continue;
                }
                // right neighbour and lower neighbour
                for (dc, dr) in [(1usize, 0usize), (0, 1)] {
                    let (c2, r2) = (col + dc, row + dr);
                    if c2 >= layout.cols || r2 >= layout.rows || layout.face_at(c2, r2).is_none() {
                        continue;
                    }
                    shared_edges += 1;
                    for k in 0..16 {
                        let t = (k as f64 + 0.5) / 16.0 * sof as f64;
                        let (px, py) = if dc == 1 { ((c2 * sof) as f64, (row * sof) as f64 + t) } else { ((col * sof) as f64 + t, (r2 * sof) as f64) };
                        let (a, b) = if dc == 1 { ((px - eps, py), (px + eps, py)) } else { ((px, py - eps), (px, py + eps)) };
                        let da = layout.pixel_direction(w, a.0, a.1).unwrap();
                        let db = layout.pixel_direction(w, b.0, b.1).unwrap();
                        assert!((da - db).length() < 1e-5, "{p:?}: cells ({col},{row})-({c2},{r2}) at t={t}: {da:?} vs {db:?}");
                    }
                }
            }
        }
        assert_eq!(shared_edges, 5, "{p:?}: a cross has 5 edges shared inside the image");
    }

    #[test]
    fn crosses_are_continuous_across_shared_edges() {
        check_continuous(Projection::HorizontalCross, &HORIZONTAL);
        check_continuous(Projection::VerticalCross, &VERTICAL);
    }

    #[test]
    fn vertical_cross_bottom_face_wraps_to_top_face() {
        // The rotated +Z face's bottom edge meets +Y's top edge on the sphere.
        let sof = 32usize;
        let w = 3 * sof;
        for k in 0..8 {
            let t = (k as f64 + 0.5) / 8.0 * sof as f64;
            let bottom = VERTICAL.pixel_direction(w, sof as f64 + t, 4.0 * sof as f64 - 1e-7).unwrap();
            let top = VERTICAL.pixel_direction(w, sof as f64 + t, 1e-7).unwrap();
            assert!((bottom - top).length() < 1e-5, "t={t}: {bottom:?} vs {top:?}");
        }
        // Horizontal cross: +Z's right edge wraps to −X's left edge.
        let w = 4 * sof;
        for k in 0..8 {
            let t = (k as f64 + 0.5) / 8.0 * sof as f64;
            let right = HORIZONTAL.pixel_direction(w, 4.0 * sof as f64 - 1e-7, sof as f64 + t).unwrap();
            let left = HORIZONTAL.pixel_direction(w, 1e-7, sof as f64 + t).unwrap();
            assert!((right - left).length() < 1e-5, "t={t}: {right:?} vs {left:?}");
        }
    }
}
