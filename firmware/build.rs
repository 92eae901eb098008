//! On the Cortex-M4F (`thumbv7em-none-eabihf`), whose FPU is single
//! precision, every f64 operation is a call into a software routine. This
//! links the GNU Arm toolchain's routines for addition, subtraction,
//! multiplication, comparison and conversion (libgcc's hand-written
//! Thumb-2 assembly, `ieee754-df.S`) ahead of compiler_builtins' portable
//! ones: the same correctly rounded IEEE-754 results in about half the
//! instructions (BENCHMARKS.md). Division stays
//! compiler_builtins' (libgcc's is a bit-serial loop, five times slower).
//!
//! Without `arm-none-eabi-gcc` (Debian: gcc-arm-none-eabi) the image builds
//! as before, with compiler_builtins' routines and a warning: correct, but
//! slower than the tick budget was measured with. `ELASTICA_SOFT_FLOAT=builtins`
//! forces that build (to measure the difference). Host builds are untouched.
use std::path::{Path, PathBuf};
use std::process::Command;
use std::{env, fs};

/// The members of libgcc taken, and the symbols of theirs not taken.
const MEMBERS: [&str; 7] = [
    "_arm_addsubdf3.o",
    "_arm_muldivdf3.o",
    "_arm_cmpdf2.o",
    "_arm_unorddf2.o",
    "_arm_fixdfsi.o",
    "_arm_fixunsdfsi.o",
    "_arm_truncdfsf2.o",
];
const KEEP_BUILTINS: [&str; 2] = ["__aeabi_ddiv", "__divdf3"];
/// The multilib of the target: Thumb, ARMv7E-M, single-precision FPU,
/// hard-float calling convention (the `__aeabi_*` routines themselves use
/// the base convention either way).
const MULTILIB: [&str; 4] = [
    "-mthumb",
    "-mcpu=cortex-m4",
    "-mfloat-abi=hard",
    "-mfpu=fpv4-sp-d16",
];

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=ELASTICA_SOFT_FLOAT");
    // Where the GNU Arm toolchain is looked for: a build made without it is
    // made again once it appears (a new PATH, or the program installed).
    println!("cargo:rerun-if-env-changed=PATH");
    build_info();
    if env::var("TARGET").as_deref() != Ok("thumbv7em-none-eabihf") {
        return;
    }
    if env::var("ELASTICA_SOFT_FLOAT").as_deref() == Ok("builtins") {
        println!("cargo:warning=ELASTICA_SOFT_FLOAT=builtins: compiler_builtins' f64 routines");
        return;
    }
    let Some(out) = env::var_os("OUT_DIR").map(PathBuf::from) else {
        return;
    };
    if let Err(why) = link_libgcc_float(&out) {
        println!(
            "cargo:warning=f64 arithmetic from compiler_builtins (slower than measured): {why}. \
             Install the GNU Arm toolchain (Debian: apt-get install gcc-arm-none-eabi)."
        );
        // Not found: every place PATH names is watched for it (a path
        // that does not exist makes cargo run this script again each
        // build, which is what a build without the toolchain wants).
        for dir in env::split_paths(&env::var_os("PATH").unwrap_or_default()) {
            println!(
                "cargo:rerun-if-changed={}",
                dir.join("arm-none-eabi-gcc").display()
            );
        }
    }
}

/// Which build this is, for the Build request (`app::BUILD`): the git
/// commit (12 hex digits, `unknown` outside a checkout), whether the
/// tracked files had changes when this script last ran, and the profile.
/// The script runs again when HEAD, its branch or the index moves.
fn build_info() {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    println!("cargo:rustc-env=ELASTICA_COMMIT={commit}");
    println!("cargo:rustc-env=ELASTICA_DIRTY={}", u8::from(dirty));
    let profile = env::var("PROFILE").unwrap_or_default();
    println!(
        "cargo:rustc-env=ELASTICA_RELEASE={}",
        u8::from(profile == "release")
    );
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        let dir = PathBuf::from(dir);
        println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
        println!("cargo:rerun-if-changed={}", dir.join("index").display());
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={}", dir.join(r).display());
        }
    }
}

/// Extracts the routines into `out/libelastica_libgcc_float.a` and links it.
fn link_libgcc_float(out: &Path) -> Result<(), String> {
    let gcc = Command::new("arm-none-eabi-gcc")
        .args(MULTILIB)
        .arg("-print-libgcc-file-name")
        .output()
        .map_err(|e| format!("arm-none-eabi-gcc: {e}"))?;
    let libgcc = PathBuf::from(String::from_utf8_lossy(&gcc.stdout).trim());
    if !gcc.status.success() || !libgcc.is_file() {
        return Err(format!(
            "no libgcc.a for the multilib ({})",
            libgcc.display()
        ));
    }
    println!("cargo:rerun-if-changed={}", libgcc.display());
    let dir = out.join("libgcc-float");
    fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    run(Command::new("arm-none-eabi-ar")
        .arg("x")
        .arg(&libgcc)
        .args(MEMBERS)
        .current_dir(&dir))?;
    let mut localize = Command::new("arm-none-eabi-objcopy");
    for s in KEEP_BUILTINS {
        localize.args(["-L", s]);
    }
    run(localize.arg("_arm_muldivdf3.o").current_dir(&dir))?;
    let lib = out.join("libelastica_libgcc_float.a");
    let _ = fs::remove_file(&lib);
    run(Command::new("arm-none-eabi-ar")
        .arg("rcs")
        .arg(&lib)
        .args(MEMBERS)
        .current_dir(&dir))?;
    println!("cargo:rustc-link-search=native={}", out.display());
    println!("cargo:rustc-link-lib=static=elastica_libgcc_float");
    Ok(())
}

fn run(c: &mut Command) -> Result<(), String> {
    let name = format!("{:?}", c.get_program());
    match c.status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(format!("{name} failed ({s})")),
        Err(e) => Err(format!("{name}: {e}")),
    }
}
