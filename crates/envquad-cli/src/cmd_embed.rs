//! `envquad embed MAP RULE -o MAP_WITH_RULE.exr`: a float EXR copy of the map carrying the
//! rule in its header (attribute `envquadRule`), readable by `envquad export` and by
//! `envquad::export::read_embedded_rule`.

use clap::Args;
use envquad::envmap::{self, LoadOptions, Projection};
use envquad::export::{embed::check_rule_fits_map, embed_rule, EMBED_ATTRIBUTE};
use envquad::io::{NonFinitePolicy, ReadOptions, RgbeConvention};
use envquad::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct EmbedArgs {
    /// The map (.exr, .hdr, .pfm; any projection envquad reads).
    pub map: PathBuf,
    /// The rule file built for that map.
    pub rule: PathBuf,
    /// Output OpenEXR file (float RGB, lossless) with the rule in its header.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Projection of the input; detected from the EXR envmap attribute or the aspect ratio when omitted.
    #[arg(long, value_parser = parse_projection)]
    pub projection: Option<Projection>,
    /// Set NaN/Inf pixels to zero (and count them) instead of refusing the map.
    #[arg(long)]
    pub zero_nonfinite: bool,
    /// RGBE mantissa decoding for Radiance .hdr: radiance = (m+0.5)·2^(e−136), truncate = m·2^(e−136).
    #[arg(long, default_value = "radiance", value_parser = ["radiance", "truncate"])]
    pub rgbe: String,
    /// Embed even if the rule records a different map size.
    #[arg(long)]
    pub force: bool,
    /// No summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

fn parse_projection(s: &str) -> std::result::Result<Projection, String> {
    Projection::parse(s).map_err(|e| e.to_string())
}

pub fn run(a: EmbedArgs) -> Result<()> {
    let ext = a.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("exr") {
        return Err(Error::unsupported(&a.output, "the map with its rule is an OpenEXR file: give -o a name ending in .exr"));
    }
    crate::common::check_outputs(&[("the map", &a.map), ("the rule", &a.rule)], &[("-o", &a.output)])?;
    let set = envquad::rule::read_rule_file(&a.rule)?;
    let read = ReadOptions {
        nonfinite: if a.zero_nonfinite { NonFinitePolicy::Zero } else { NonFinitePolicy::Error },
        rgbe: if a.rgbe == "truncate" { RgbeConvention::Truncate } else { RgbeConvention::Radiance },
    };
    let map = envmap::load(&a.map, &LoadOptions { projection: a.projection, read, ..LoadOptions::default() })?;
    if !a.force {
        if let Err(Error::InvalidInput { context, message }) = check_rule_fits_map(&set, map.width(), map.height(), &a.map.display().to_string()) {
            return Err(Error::invalid_input(context, format!("{message} (pass --force to embed it anyway)")));
        }
    }
    embed_rule(&a.output, &map.image, map.projection, &set)?;
    if !a.quiet {
        let lights: usize = set.composite.as_ref().map_or(set.rules[0].lights.len(), |c| c.lights.len());
        println!(
            "wrote {} ({}x{} {}, float RGB) with {} ({} rule{}, {} lights) in its '{EMBED_ATTRIBUTE}' header attribute",
            a.output.display(),
            map.width(),
            map.height(),
            map.projection.name(),
            a.rule.display(),
            set.rules.len(),
            if set.rules.len() == 1 { "" } else { "s" },
            lights
        );
    }
    Ok(())
}
