//! Outputs never leave their directory, inputs are bounded, and a run's outputs replace the
//! previous run's as a whole: each case of the review reproduced from its commands, checking
//! that nothing outside OUT changed (a sentinel folder's names, contents and modification
//! times), or that the input is refused with one line.

mod common;

use common::scratch_dir;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Run `rover-mdo ARGS` (with `env`), killing it after `limit` (a hang fails the test);
/// returns the exit code (`None`: ended by a signal) and standard error.
fn run_env(args: &[&str], env: &[(&str, String)], limit: Duration) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rover-mdo"));
    cmd.args(args).stdout(Stdio::null()).stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("run rover-mdo");
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut err = String::new();
        let _ = stderr.read_to_string(&mut err);
        err
    });
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status.code(), reader.join().unwrap());
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("rover-mdo {args:?} still running after {limit:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn run(args: &[&str]) -> (Option<i32>, String) {
    run_env(args, &[], Duration::from_secs(300))
}

fn ok(args: &[&str]) {
    let (code, err) = run(args);
    assert_eq!(code, Some(0), "rover-mdo {args:?}: {err}");
}

/// The command fails cleanly with one line `error: ...` containing `needle`, well within a
/// generous bound (a hang or a runaway read fails the test).
fn refused(args: &[&str], needle: &str) -> String {
    let (code, err) = run_env(args, &[], Duration::from_secs(30));
    assert_eq!(code, Some(1), "rover-mdo {args:?}: status {code:?}, stderr:\n{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "rover-mdo {args:?}: not one line:\n{err}");
    assert!(
        lines[0].starts_with("error: ") && err.contains(needle),
        "{needle:?} missing: {err}"
    );
    err
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// Every entry below `dir` (not following links): its kind, contents and modification time.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, String> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let m = std::fs::symlink_metadata(&p).unwrap();
            if m.is_dir() {
                stack.push(p.clone());
            }
            let body = if m.is_file() {
                std::fs::read(&p).unwrap()
            } else {
                Vec::new()
            };
            out.insert(p, format!("{:?} {:?} {:?}", m.file_type(), body, m.modified().unwrap()));
        }
    }
    out
}

/// A sentinel folder with two files, and its snapshot.
fn sentinel(d: &Path) -> (PathBuf, BTreeMap<PathBuf, String>) {
    let v = d.join("victim");
    std::fs::create_dir_all(v.join("sub")).unwrap();
    std::fs::write(v.join("a.txt"), "keep me").unwrap();
    std::fs::write(v.join("lock.txt"), "keep me too").unwrap();
    std::fs::write(v.join("sub/b.svg"), "<svg/>").unwrap();
    let snap = snapshot(&v);
    (v, snap)
}

fn manifest(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap()
}

/// Add `entry` to the files of `out`'s manifest.
fn tamper(out: &Path, entry: &str) {
    let mut m = manifest(out);
    m["files"].as_array_mut().unwrap().push(serde_json::json!(entry));
    std::fs::write(out.join("manifest.json"), m.to_string()).unwrap();
}

#[cfg(unix)]
#[test]
fn regression_1_a_run_never_deletes_through_a_symlinked_directory_inside_out() {
    let d = scratch_dir("case1");
    let (victim, before) = sentinel(&d);
    let o = d.join("o");
    ok(&["study", "--quick", "--quiet", "--out", &s(&o)]);
    std::os::unix::fs::symlink(&victim, o.join("link")).unwrap();
    tamper(&o, "link/a.txt");
    ok(&["sensitivity", "--quick", "--quiet", "--replace", "--out", &s(&o)]);
    assert_eq!(snapshot(&victim), before, "--replace changed a file outside OUT");
    // A covering study removes the same way.
    tamper(&o, "link/sub/b.svg");
    ok(&["study", "--quick", "--quiet", "--out", &s(&o)]);
    assert_eq!(snapshot(&victim), before, "a covering run changed a file outside OUT");
    let files = manifest(&o)["files"].as_array().unwrap().clone();
    assert!(
        files.iter().all(|f| !f.as_str().unwrap().starts_with("link")),
        "{files:?}"
    );
}

#[cfg(unix)]
#[test]
fn regression_2_the_lock_file_is_never_followed_through_a_symlink() {
    let d = scratch_dir("case2");
    let (victim, before) = sentinel(&d);
    let o2 = d.join("o2");
    std::fs::create_dir_all(&o2).unwrap();
    std::os::unix::fs::symlink(victim.join("lock.txt"), o2.join(".rover-mdo.lock")).unwrap();
    refused(&["sim", "--duration-s", "5", "--out", &s(&o2)], "is a symbolic link");
    refused(&["study", "--quick", "--quiet", "--out", &s(&o2)], "is a symbolic link");
    assert_eq!(snapshot(&victim), before);
    // A hard link to a file elsewhere is refused too: truncating it would change that file.
    std::fs::remove_file(o2.join(".rover-mdo.lock")).unwrap();
    std::fs::hard_link(victim.join("lock.txt"), o2.join(".rover-mdo.lock")).unwrap();
    let before = snapshot(&victim);
    refused(&["sim", "--duration-s", "5", "--out", &s(&o2)], "hard link");
    assert_eq!(snapshot(&victim), before);
}

#[cfg(unix)]
#[test]
fn regression_3_outputs_are_never_written_through_a_symlinked_subdirectory() {
    let d = scratch_dir("case3");
    let (victim, before) = sentinel(&d);
    let o = d.join("o");
    ok(&["study", "--quick", "--quiet", "--out", &s(&o)]);
    let run_id = manifest(&o)["run_id"].clone();
    std::fs::remove_dir_all(o.join("plots")).unwrap();
    std::os::unix::fs::symlink(&victim, o.join("plots")).unwrap();
    refused(
        &["study", "--quick", "--quiet", "--out", &s(&o)],
        "plots is a symbolic link",
    );
    assert_eq!(snapshot(&victim), before, "SVGs landed outside OUT");
    assert_eq!(manifest(&o)["run_id"], run_id, "the refused run changed the manifest");
}

/// A PDS3 label of a 4 × 4 image of 16-bit integers whose `^IMAGE` is `pointer`.
fn label(dir: &Path, name: &str, pointer: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(
        &p,
        format!(
            "PDS_VERSION_ID = PDS3\nRECORD_TYPE = FIXED_LENGTH\nRECORD_BYTES = 8\n^IMAGE = \"{pointer}\"\n\
             OBJECT = IMAGE\nLINES = 4\nLINE_SAMPLES = 4\nSAMPLE_TYPE = LSB_INTEGER\nSAMPLE_BITS = 16\n\
             END_OBJECT = IMAGE\nOBJECT = IMAGE_MAP_PROJECTION\nMAP_SCALE = 1 <METERS/PIXEL>\n\
             LINE_PROJECTION_OFFSET = 0\nSAMPLE_PROJECTION_OFFSET = 0\nEND_OBJECT = IMAGE_MAP_PROJECTION\nEND\n"
        ),
    )
    .unwrap();
    p
}

#[cfg(unix)]
#[test]
fn regression_4_inputs_are_regular_files_of_bounded_size() {
    let d = scratch_dir("case4");
    fn dem(p: &Path) -> [String; 5] {
        ["sim", "--duration-s", "1", "--dem", &s(p)].map(String::from)
    }
    fn args(v: &[String; 5]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }
    // ^IMAGE = /dev/zero grew the process to 22.8 GB; absolute and ../ pointers leave the
    // label's folder.
    for (name, pointer) in [
        ("zero.lbl", "/dev/zero"),
        ("up.lbl", "../up.img"),
        ("abs.lbl", "/etc/hostname"),
    ] {
        let l = label(&d, name, pointer);
        refused(&args(&dem(&l)), "a pointer must name a file in the label's folder");
    }
    // A FIFO blocked forever: as the image, as a study's data file and as a manifest.
    let fifo = |p: &Path| assert!(Command::new("mkfifo").arg(p).status().unwrap().success());
    fifo(&d.join("FIFO.IMG"));
    let l = label(&d, "fifo.lbl", "FIFO.IMG");
    refused(&args(&dem(&l)), "is a FIFO, not a regular file");
    fifo(&d.join("data.csv"));
    let study = d.join("study.toml");
    std::fs::write(&study, "name = \"fifo\"\n[testbed]\ndata = \"data.csv\"\n").unwrap();
    refused(
        &["study", &s(&study), "--quiet", "--out", &s(&d.join("out"))],
        "is a FIFO",
    );
    assert!(!d.join("out").exists(), "a refused study left its output directory");
    let o = d.join("o");
    std::fs::create_dir_all(&o).unwrap();
    fifo(&o.join("manifest.json"));
    refused(&["sensitivity", "--quick", "--quiet", "--out", &s(&o)], "is a FIFO");
    // A device as a study file.
    refused(
        &["study", "/dev/zero", "--quiet", "--out", &s(&d.join("out"))],
        "is a device",
    );
    // Calibration data have a row limit (200,000 rows ran past two minutes).
    let big = d.join("big.csv");
    let mut text =
        String::from("radius_m,width_m,grousers,grouser_height_m,load_n,slip,sinkage_m,drawbar_pull_n,torque_nm\n");
    for _ in 0..200_000 {
        text.push_str("0.045,0.06,0,0,48,0.5,0.012,2.08,0.86\n");
    }
    std::fs::write(&big, text).unwrap();
    refused(
        &[
            "wheel",
            "calibrate",
            "--data",
            &s(&big),
            "--fit",
            "K",
            "--out",
            &s(&d.join("cal")),
        ],
        "200000 data rows, over the limit of 10000 rows",
    );
}

#[test]
fn regression_5_a_map_larger_than_memory_is_refused_before_allocation() {
    let d = scratch_dir("case5");
    let asc = d.join("huge.asc");
    std::fs::write(
        &asc,
        "ncols 100000000\nnrows 100000000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3 4\n",
    )
    .unwrap();
    let e = refused(
        &["sim", "--duration-s", "1", "--dem", &s(&asc)],
        "100000000 × 100000000 cells",
    );
    assert!(e.contains("bytes") && e.contains("budget"), "{e}");
    let l = d.join("huge.lbl");
    std::fs::write(
        &l,
        "PDS_VERSION_ID = PDS3\nRECORD_BYTES = 8\n^IMAGE = \"HUGE.IMG\"\nOBJECT = IMAGE\nLINES = 1000000000\n\
         LINE_SAMPLES = 1000000000\nSAMPLE_TYPE = LSB_INTEGER\nSAMPLE_BITS = 16\nEND_OBJECT = IMAGE\nEND\n",
    )
    .unwrap();
    std::fs::write(d.join("HUGE.IMG"), [0u8; 64]).unwrap();
    refused(
        &["sim", "--duration-s", "1", "--dem", &s(&l)],
        "cells = 1e18 would need 1.36e20 bytes",
    );
}

#[test]
fn regression_7_leftovers_of_a_killed_checkpoint_go_and_a_refused_study_leaves_no_directory() {
    let d = scratch_dir("case7");
    let cp = d.join("cp.json");
    // A `moo run --checkpoint` killed by SIGKILL leaves `.cp.json.tmpPID` (a dead process).
    let leftover = d.join(".cp.json.tmp4194999");
    std::fs::write(&leftover, "partial").unwrap();
    let moo = |extra: &[&str]| {
        let mut a = vec!["moo", "run", "zdt1", "--pop", "8", "--gen", "2", "--quiet"];
        a.extend_from_slice(extra);
        a.iter().map(|x| x.to_string()).collect::<Vec<_>>()
    };
    let cps = s(&cp);
    let front = s(&d.join("front.csv"));
    let a = moo(&["--checkpoint", &cps, "--csv", &front]);
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!leftover.exists(), "the next run left the killed run's temporary file");
    std::fs::write(&leftover, "partial").unwrap();
    ok(&[
        "moo",
        "run",
        "--resume",
        &cps,
        "--gen",
        "3",
        "--quiet",
        "--checkpoint",
        &cps,
        "--csv",
        &front,
    ]);
    assert!(!leftover.exists(), "a resume left the killed run's temporary file");
    // A study refused before any work (here: its thread count) leaves no directory.
    let out = d.join("new/out");
    refused(
        &["study", "--quick", "--quiet", "--threads", "100000", "--out", &s(&out)],
        "--threads",
    );
    assert!(!d.join("new").exists(), "a refused study left {}", out.display());
}

/// The files of a run (not the lock, the checkpoint or temporaries), relative to `out`.
fn output_files(out: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for sub in ["", "plots"] {
        let Ok(rd) = std::fs::read_dir(out.join(sub)) else {
            continue;
        };
        for e in rd.filter_map(|e| e.ok()) {
            let n = e.file_name().into_string().unwrap();
            if e.file_type().unwrap().is_file() && !n.starts_with('.') && n != "checkpoint.json" {
                v.push(if sub.is_empty() { n } else { format!("{sub}/{n}") });
            }
        }
    }
    v.sort();
    v
}

/// `out` holds exactly one whole run: its manifest lists every output file there and only
/// those, and the summary and the report carry the manifest's run id. Returns the run id.
fn one_whole_run(out: &Path) -> String {
    let m = manifest(out);
    let id = m["run_id"].as_str().unwrap().to_string();
    let mut listed: Vec<String> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .filter(|f| f != "checkpoint.json")
        .collect();
    listed.push("manifest.json".into());
    listed.sort();
    assert_eq!(output_files(out), listed, "the directory is not the manifest's run");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["run_id"], id.as_str(), "summary.json of another run");
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains(&id), "report.html of another run");
    id
}

/// A SIGKILL after each file operation of a study's outputs (`ROVER_MDO_ABORT_AFTER_FILE_OPS`
/// makes the process abort there, with no clean-up). Before the commit point the directory
/// is the previous run, whole; after it, the next lock of the directory completes the new
/// one before anything else. Either way one whole run, and a rerun succeeds.
#[test]
fn regression_7_a_kill_at_every_write_leaves_one_whole_run() {
    let d = scratch_dir("kill");
    let out = d.join("o");
    let outs = s(&out);
    let study = ["study", "--quick", "--quiet", "--no-compare", "--out", outs.as_str()];
    ok(&study);
    let mut previous = one_whole_run(&out);
    let mut n = 1u32;
    let (mut before_commit, mut after_commit) = (0, 0);
    loop {
        let (code, err) = run_env(
            &study,
            &[("ROVER_MDO_ABORT_AFTER_FILE_OPS", n.to_string())],
            Duration::from_secs(300),
        );
        if code == Some(0) {
            // Past the last file operation: the run completed.
            let id = one_whole_run(&out);
            assert_ne!(id, previous);
            break;
        }
        assert_eq!(code, None, "op {n}: not killed: {err}");
        let committed = out.join(rover_io::study::outdir::COMMIT_DIR).exists();
        if committed {
            after_commit += 1;
        } else if one_whole_run(&out) == previous {
            // Before the commit point: the previous run, untouched (after the last step of
            // the swap: the new one, whole).
            before_commit += 1;
        }
        // The next lock completes a committed run and removes the staging leftovers.
        drop(rover_io::run::RunDir::acquire(&out).unwrap());
        let id = one_whole_run(&out);
        let leftovers: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().into_string().unwrap())
            .filter(|f| f.contains(".tmp") || f == rover_io::study::outdir::COMMIT_DIR)
            .collect();
        assert!(leftovers.is_empty(), "op {n}: {leftovers:?}");
        previous = id;
        n += 1;
        assert!(n < 400, "the study never completed");
    }
    assert!(n > 30, "only {n} file operations: the hook counts too few");
    assert!(
        before_commit > 20 && after_commit > 10,
        "kills before the commit point {before_commit}, after it {after_commit}"
    );
    ok(&study);
    one_whole_run(&out);
}
