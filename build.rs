//! Records the git commit, whether the tree was dirty, and the rustc version, for the metadata
//! of every results file.

use std::process::Command;

fn output(cmd: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(cmd).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = output("git", &["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = match output("git", &["status", "--porcelain", "--untracked-files=no"]) {
        Some(s) if s.is_empty() => "no",
        Some(_) => "yes",
        None => "unknown",
    };
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let rustc = output(&rustc, &["--version"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=EDHDP_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=EDHDP_GIT_DIRTY={dirty}");
    println!("cargo:rustc-env=EDHDP_RUSTC={rustc}");
    for path in [
        ".git/HEAD",
        ".git/index",
        "src",
        "plants/src",
        "Cargo.toml",
        "build.rs",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
}
