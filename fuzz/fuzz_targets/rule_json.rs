//! Rule files (rule/file.rs, docs/FORMAT.md) through `envquad::rule::rule_from_json`. A rule
//! that is accepted must survive `rule_to_json` and a second read unchanged.
#![no_main]
use envquad::rule::{rule_from_json, rule_to_json};
use envquad_fuzz::{check_error, text};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some(text) = text(data) else { return };
    let name = Path::new("fuzz.rule.json");
    match rule_from_json(text, name) {
        Ok(set) => {
            let again = rule_from_json(&rule_to_json(&set), name).unwrap_or_else(|e| panic!("a rule read back from rule_to_json is refused: {e}"));
            assert!(again == set, "rule_to_json then rule_from_json changed the rule");
        }
        Err(e) => check_error(&e, name),
    }
});
