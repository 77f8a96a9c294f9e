//! Build script of the `duet` binary: with the `mujoco` feature, records the folder of
//! `libmujoco.so` (`MUJOCO_DYNAMIC_LINK_DIR`, which mujoco-rs links from) as the binary's rpath,
//! so that `duet` and the test binaries find the library without `LD_LIBRARY_PATH`.

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    if let Some(folder) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        // mujoco-rs's own build script fails first when the variable is unset or wrong.
        println!(
            "cargo::rustc-link-arg=-Wl,-rpath,{}",
            std::path::Path::new(&folder).display()
        );
    }
}
