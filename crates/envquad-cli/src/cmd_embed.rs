//! `envquad embed MAP RULE -o MAP_WITH_RULE.exr`: a float EXR copy of the map carrying the
//! rule in its header (attribute `envquadRule`), readable by `envquad export` and by
//! `envquad::export::read_embedded_rule`.

use crate::common::{check_rule_for_map, load_map, MapOptions, ProjectionParser};
use clap::Args;
use envquad::envmap::Projection;
use envquad::export::{embed_rule, EMBED_ATTRIBUTE};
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
    #[arg(long, value_parser = ProjectionParser)]
    pub projection: Option<Projection>,
    /// Set NaN/Inf pixels to zero (and count them) instead of refusing the map.
    #[arg(long)]
    pub zero_nonfinite: bool,
    /// RGBE mantissa decoding for Radiance .hdr: radiance = (m+0.5)·2^(e−136), truncate = m·2^(e−136)
    /// [default: the rule's recorded decoding, else radiance].
    #[arg(long, value_parser = ["radiance", "truncate"])]
    pub rgbe: Option<String>,
    /// Embed even if the rule records a different map (size, projection, total ∫ L dω).
    #[arg(long)]
    pub force: bool,
    /// No summary line.
    #[arg(short, long)]
    pub quiet: bool,
    /// Worker threads (results do not depend on it) [default: all cores].
    #[arg(long)]
    pub threads: Option<usize>,
}

pub fn run(a: EmbedArgs) -> Result<()> {
    crate::common::in_pool(a.threads, || run_in_pool(a))
}

fn run_in_pool(a: EmbedArgs) -> Result<()> {
    if !crate::common::has_extension(&a.output, "exr") {
        return Err(Error::unsupported(&a.output, "the map with its rule is an OpenEXR file: give -o a name ending in .exr"));
    }
    crate::common::check_outputs(&[("the map", &a.map), ("the rule", &a.rule)], &[("-o", &a.output)])?;
    let set = envquad::rule::read_rule_file(&a.rule)?;
    // The pixels written do not depend on the orientation: read the map in the rule's, so
    // that only the size, projection and total are compared.
    let opts = MapOptions { projection: a.projection, up: None, rotate_deg: None, zero_nonfinite: a.zero_nonfinite, rgbe: a.rgbe.clone(), color_space: None };
    let map = load_map(Some(&a.map), &opts.or_rule_source(&set.source))?;
    if !a.force {
        if let Err(Error::InvalidInput { context, message }) = check_rule_for_map(&map, &set, &a.rule) {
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
