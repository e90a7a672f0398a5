//! The limits of options whose cost grows with their value (issue 28,
//! item 3): `--speed` from 0.01x to 1,000,000x, `--scale` within the
//! window-buffer budget; each past its limit is a usage error (exit 2)
//! that writes nothing.

#[allow(dead_code)]
mod common;

#[test]
fn speeds_outside_their_range_are_usage_errors() {
    let dir = common::scratch("speed");
    for speed in [
        "0.009x", "1e-7x", "5e-324x", "1000001x", "0x", "nanx", "infx",
    ] {
        let o = common::run(&dir, &["render", "--gif", "g.gif", "--speed", speed]);
        assert_eq!(o.status.code(), Some(2), "{speed}: {}", common::stderr(&o));
        assert!(
            common::stderr(&o).contains("from 0.01 to 1000000"),
            "{speed}"
        );
        assert!(common::names(&dir).is_empty(), "{speed} wrote something");
    }
    for speed in ["0.01x", "1000000x"] {
        let o = common::run(&dir, &["render", "--gif", "g.gif", "--speed", speed]);
        assert!(o.status.success(), "{speed}: {}", common::stderr(&o));
    }
}

#[test]
fn a_scale_past_the_window_budget_is_a_usage_error() {
    let dir = common::scratch("scale");
    for (mode, scale) in [
        ("0x107", "8"),
        ("0x107", "16"),
        ("0x105", "10"),
        ("0x101", "15"),
    ] {
        let o = common::run(&dir, &["play", "--mode", mode, "--scale", scale]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{mode} {scale}: {}",
            common::stderr(&o)
        );
        assert!(
            common::stderr(&o).contains("256 MiB"),
            "{}",
            common::stderr(&o)
        );
    }
    // Within the budget the scale is taken (and the run fails only for
    // want of a display).
    let o = common::run(&dir, &["play", "--mode", "0x107", "--scale", "7"]);
    assert!(
        !common::stderr(&o).contains("256 MiB"),
        "{}",
        common::stderr(&o)
    );
}
