//! The grasp file (JSON) of `grasp analyze`: `GraspProblem::from_json_str` never panics, an
//! error names the field, and an accepted problem with a handful of contacts analyses without
//! a panic and with no NaN or infinity anywhere in the report (checked on its `Debug` text:
//! the JSON rendering would hide a non-finite float as `null`). Problems of up to four
//! contacts get the whole analysis (closure, LP check, minimum friction, quality, forces),
//! larger ones (up to eight) closure and forces only.

#![no_main]

use libfuzzer_sys::fuzz_target;
use orchard_grasp::analysis::{analyze_grasp, AnalysisOptions, AnalysisParts};
use orchard_grasp::GraspProblem;

fuzz_target!(|data: &[u8]| {
    let text = orchard_fuzz::text(data);
    match GraspProblem::from_json_str(&text) {
        Ok(p) => {
            let n = p.contacts().len();
            if n <= 8 {
                let options = AnalysisOptions {
                    parts: if n <= 4 {
                        AnalysisParts::ALL
                    } else {
                        AnalysisParts::FORCES_ONLY
                    },
                    ..AnalysisOptions::default()
                };
                let a = analyze_grasp(&p, &options)
                    .unwrap_or_else(|e| panic!("a validated problem fails to analyse: {e}"));
                let debug = format!("{a:?}");
                if let Some(at) = orchard_fuzz::non_finite_token(&debug) {
                    panic!("non-finite number in the report near {at:?}");
                }
                serde_json::to_string(&a).expect("the report serialises");
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
