//! `envquad info MAP`: resolution, projection, luminance statistics, total ∫ L dω.

use crate::common::{load_map, MapOptions};
use clap::Args;
use envquad::Result;
use std::path::PathBuf;

#[derive(Args)]
pub struct InfoArgs {
    /// The map (.exr, .hdr, .pfm); the embedded default map when omitted.
    pub map: Option<PathBuf>,
    #[command(flatten)]
    pub map_opts: MapOptions,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Worker threads (results do not depend on it) [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

pub fn run(a: InfoArgs) -> Result<()> {
    crate::common::in_pool(a.threads, || run_in_pool(a))
}

fn run_in_pool(a: InfoArgs) -> Result<()> {
    let map = load_map(a.map.as_deref(), &a.map_opts)?;
    let s = envquad::envmap::stats(&map);
    if a.json {
        let mut v = serde_json::to_value(&s).expect("stats serialize");
        let o = v.as_object_mut().expect("object");
        o.insert("file".into(), map.source.file.clone().into());
        o.insert("format".into(), map.source.format.clone().into());
        o.insert("rgbe_decoding".into(), serde_json::to_value(&map.source.rgbe_decoding).unwrap());
        o.insert("clamped_negative_pixels".into(), map.source.clamped_negative_pixels.into());
        o.insert("zeroed_nonfinite_pixels".into(), map.source.zeroed_nonfinite_pixels.into());
        o.insert("rotate_deg".into(), map.world_from_env.rotate_deg.into());
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
        return Ok(());
    }
    let d = s.brightest_direction;
    println!("file                 {}", map.source.file);
    println!("format               {}{}", map.source.format, map.source.rgbe_decoding.as_ref().map(|r| format!(" (RGBE decoding: {r})")).unwrap_or_default());
    println!("resolution           {} x {}", s.width, s.height);
    println!("projection           {}", s.projection.name());
    println!("channels             RGB (linear)");
    println!("luminance min/mean/max  {:.6e} / {:.6e} / {:.6e}  (median {:.6e})", s.min_luminance, s.mean_luminance, s.max_luminance, s.median_luminance);
    println!("total ∫ L dω (RGB)   [{:.6e}, {:.6e}, {:.6e}]  (luminance {:.6e})", s.total_rgb[0], s.total_rgb[1], s.total_rgb[2], s.total_luminance);
    println!("dynamic range        {:.4e}", s.dynamic_range);
    if s.all_black {
        println!("brightest direction  none: no pixel is lit");
    } else {
        println!("brightest direction  ({:+.5}, {:+.5}, {:+.5})  at pixel ({}, {})", d.x, d.y, d.z, s.brightest_pixel.0, s.brightest_pixel.1);
    }
    println!("black pixels         {}{}", s.black_pixels, if s.all_black { "  (the map is all black)" } else { "" });
    println!("clamped negatives    {}", map.source.clamped_negative_pixels);
    if map.source.zeroed_nonfinite_pixels > 0 {
        println!("zeroed NaN/Inf       {}", map.source.zeroed_nonfinite_pixels);
    }
    Ok(())
}
