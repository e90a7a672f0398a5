use super::*;

#[test]
fn error_stats_of_identical_and_different_images() {
    let a = vec![10u8, 20, 30, 40, 50, 60];
    let e = ErrorStats::compare(&a, &a);
    assert_eq!((e.max_diff, e.differing_pixels, e.psnr_db), (0, 0.0, None));
    let mut b = a.clone();
    b[4] = 53;
    let e = ErrorStats::compare(&b, &a);
    assert_eq!(e.max_diff, 3);
    assert_eq!(e.differing_pixels, 0.5);
    assert!((e.mean_abs_diff - 0.5).abs() < 1e-12);
    assert!(e.psnr_db.unwrap() > 30.0);
}

#[test]
fn scaling_by_one_changes_nothing_and_keeps_planes_through_scaled_points() {
    let s = Scene::figure1();
    assert_eq!(scale_about_camera(&s, 1.0), s);
    let t = scale_about_camera(&s, 10.0);
    // The point (320, 1800, -1500) on the plane z = -1500 maps onto
    // the scaled plane.
    let c = s.camera;
    let p = [0, 1, 2].map(|a| c[a] + 10.0 * ([320.0, 1800.0, -1500.0][a] - c[a]));
    let ShapeDesc::Plane { normal, d } = t.objects[3].shape else {
        panic!("plane expected")
    };
    let h = normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2] + d;
    assert!(h.abs() < 1e-6, "{h}");
}

#[test]
fn json_has_the_documented_keys() {
    let m = Measurement {
        path: "fast".into(),
        scene: "figure1".into(),
        median_s: 0.01,
        min_s: 0.01,
        max_s: 0.02,
        runs: 3,
        max_diff: 1,
        mean_abs_diff: 0.1,
        differing_pixels: 0.001,
        psnr_db: None,
    };
    let v: serde_json::Value = serde_json::from_str(&to_json(&[m])).unwrap();
    for key in [
        "path",
        "scene",
        "median_s",
        "max_diff",
        "mean_abs_diff",
        "differing_pixels",
        "psnr_db",
    ] {
        assert!(v[0].get(key).is_some(), "{key}");
    }
}
