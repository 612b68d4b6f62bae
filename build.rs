//! Records the git revision the binary is built from, for the outputs'
//! provenance (`summary.json`, `results.json`): `BRAIDWORM_GIT_REVISION`,
//! the commit's hash with `-dirty` when tracked files differ from it, or
//! `unknown` outside a git checkout (a crate from a registry, a tarball).
//! Setting `BRAIDWORM_GIT_REVISION` in the environment of the build
//! overrides it.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=BRAIDWORM_GIT_REVISION");
    let revision = match std::env::var("BRAIDWORM_GIT_REVISION") {
        Ok(r) if !r.is_empty() => r,
        _ => revision(),
    };
    println!("cargo:rustc-env=BRAIDWORM_GIT_REVISION={revision}");
}

fn revision() -> String {
    let Some(hash) = git(&["rev-parse", "HEAD"]).filter(|h| !h.is_empty()) else {
        return "unknown".to_string();
    };
    // rebuild when HEAD moves: HEAD itself, the branch it names, packed
    // refs, and the index (a commit or a checkout rewrites it)
    let mut watched = vec![
        "HEAD".to_string(),
        "packed-refs".to_string(),
        "index".to_string(),
    ];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(branch);
    }
    for name in watched {
        if let Some(path) = git(&["rev-parse", "--git-path", &name]) {
            if std::path::Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
    // tracked files changed since the commit (checked when one of the
    // watched files or a source file of the crate changes)
    println!("cargo:rerun-if-changed=src");
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    if dirty {
        format!("{hash}-dirty")
    } else {
        hash
    }
}
