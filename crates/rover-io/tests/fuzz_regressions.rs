//! The inputs the fuzzer found (`fuzz/regressions/TARGET/*`) and the seed corpora
//! (`fuzz/corpus/TARGET/*`), fed to their parsers on stable Rust: each must give a value or
//! a one-line error, never a panic. `fuzz/README.md` says how a new crash input is added.

use std::path::{Path, PathBuf};

use rover_io::untrusted::{TARGETS, parse};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn inputs(kind: &str, target: &str) -> Vec<PathBuf> {
    let dir = fuzz_dir().join(kind).join(target);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| p.is_file())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn every_target_has_a_seed_corpus_and_a_fuzz_binary() {
    for t in TARGETS {
        assert!(!inputs("corpus", t).is_empty(), "fuzz/corpus/{t} is empty");
        assert!(
            fuzz_dir().join("fuzz_targets").join(format!("{t}.rs")).is_file(),
            "fuzz/fuzz_targets/{t}.rs is missing"
        );
    }
    assert!(parse("no-such-target", b"").is_none());
}

#[test]
fn the_seed_corpora_parse() {
    // The seeds are the project's own valid files: most parse; none panics.
    for t in TARGETS {
        for f in inputs("corpus", t) {
            let bytes = std::fs::read(&f).unwrap();
            let _ = parse(t, &bytes).unwrap();
        }
    }
}

#[test]
fn regression_fuzz_inputs_give_an_error_not_a_panic() {
    let mut n = 0;
    for t in TARGETS {
        for f in inputs("regressions", t) {
            let bytes = std::fs::read(&f).unwrap();
            let r = std::panic::catch_unwind(|| parse(t, &bytes));
            assert!(r.is_ok(), "{t}: {} panics", f.display());
            n += 1;
        }
    }
    assert!(n > 0, "no regression inputs under fuzz/regressions");
}
