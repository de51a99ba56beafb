//! Records the git commit of the build for `--version`, the JSON summary and the provenance
//! sidecars: `HUNTING_GIT_COMMIT` (the full hash, or `unknown` outside a git checkout or
//! without git) and `HUNTING_VERSION_LINE` (`0.1.0 (commit 0123abcd4567)`). The build
//! reruns when the checkout's HEAD or the branch it names moves.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    if let (Some(dir), Some(common)) = (
        git(&["rev-parse", "--absolute-git-dir"]),
        git(&["rev-parse", "--git-common-dir"]),
    ) {
        let common = Path::new(env!("CARGO_MANIFEST_DIR")).join(common);
        let mut watched = vec![Path::new(&dir).join("HEAD"), common.join("packed-refs")];
        if let Some(head) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watched.push(common.join(head));
        }
        // A path that does not exist would rerun the script on every build.
        for p in watched.iter().filter(|p| p.exists()) {
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
    let short: String = commit.chars().take(12).collect();
    println!("cargo:rustc-env=HUNTING_GIT_COMMIT={commit}");
    println!(
        "cargo:rustc-env=HUNTING_VERSION_LINE={} (commit {short})",
        env!("CARGO_PKG_VERSION")
    );
}
