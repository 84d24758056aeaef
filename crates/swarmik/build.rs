//! Marks which vector levels the build machine's CPU has (`cfg(swarmik_cpu_avx2)`,
//! `cfg(swarmik_cpu_avx512)`), so that the unit tests of the kernels for a level the CPU
//! lacks are reported as ignored rather than passing without running. Nothing but those test
//! attributes depends on it: the library chooses its kernels at run time.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rustc-check-cfg=cfg(swarmik_cpu_avx2)");
    println!("cargo::rustc-check-cfg=cfg(swarmik_cpu_avx512)");
    // The build script runs on the host: its CPU says nothing about another target's.
    let native = std::env::var("TARGET").ok() == std::env::var("HOST").ok();
    #[cfg(target_arch = "x86_64")]
    if native && std::env::var("CARGO_CFG_TARGET_ARCH").as_deref() == Ok("x86_64") {
        use std::arch::is_x86_feature_detected as has;
        let avx2 = has!("avx2") && has!("fma");
        if avx2 {
            println!("cargo::rustc-cfg=swarmik_cpu_avx2");
        }
        if avx2 && has!("avx512f") && has!("avx512dq") && has!("avx512vl") {
            println!("cargo::rustc-cfg=swarmik_cpu_avx512");
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = native;
}
