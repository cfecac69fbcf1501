//! `include/flowmppi.h` is what cbindgen makes of `src/lib.rs` with `cbindgen.toml`.
//!
//! Regenerate after a change of the C API: `FLOWMPPI_BLESS=1 cargo test -p flowmppi-capi --test header`.

use std::path::Path;

fn generate() -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("capi/cbindgen.toml parses");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen generates the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("the header is UTF-8")
}

#[test]
fn checked_in_header_is_up_to_date() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/flowmppi.h");
    let fresh = generate();
    if std::env::var_os("FLOWMPPI_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
        return;
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    if checked_in != fresh {
        let line = checked_in
            .lines()
            .zip(fresh.lines())
            .position(|(a, b)| a != b)
            .map_or_else(|| checked_in.lines().count().min(fresh.lines().count()) + 1, |i| i + 1);
        panic!(
            "{} is not what cbindgen generates from capi/src/lib.rs (first difference at line {line}); \
             regenerate it with `FLOWMPPI_BLESS=1 cargo test -p flowmppi-capi --test header` and commit it",
            path.display()
        );
    }
}

#[test]
fn header_declares_the_whole_api() {
    let h = generate();
    for name in [
        "fm_planner_size",
        "fm_planner_align",
        "fm_planner_init",
        "fm_planner_deinit",
        "fm_planner_plan",
        "fm_planner_reset",
        "fm_planner_name",
        "fm_planner_new",
        "fm_planner_free",
        "fm_error_message",
        "fm_version",
        "FM_ERROR_OK = 0",
        "FM_PLANNER_KIND_CFM_MPPI_STAR",
        "FM_SIZE_MCU",
        "FM_DYNAMICS_DOUBLE_INTEGRATOR",
        "FM_HORIZON 80",
        "#if !defined(FLOWMPPI_BARE_METAL)",
    ] {
        assert!(h.contains(name), "the header lacks {name:?}");
    }
}
