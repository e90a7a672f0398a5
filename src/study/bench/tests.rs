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

fn measurement(path: TracePath, scene: &str, median_s: f64, mean_abs_diff: f64) -> Measurement {
    Measurement {
        path: path.name().into(),
        scene: scene.into(),
        median_s,
        min_s: median_s,
        max_s: median_s,
        runs: 1,
        max_diff: 1,
        mean_abs_diff,
        differing_pixels: 0.0,
        psnr_db: None,
    }
}

/// The plot of the README's table (two scenes with nearly the same
/// points, Figure 1 and many-4): a panel per scene, every path's marker in
/// its colour, text in the legend column, the size documented.
#[test]
fn plot_has_a_marker_per_path_and_a_legend() {
    let rows = [
        (
            "figure1",
            [0.0318, 0.0104, 0.0210, 0.0204],
            [0.00017, 0.00017, 0.00018, 0.0],
        ),
        (
            "many-4",
            [0.0263, 0.0104, 0.0162, 0.0164],
            [0.00016, 0.00016, 0.00001, 0.0],
        ),
        (
            "many-4096",
            [9.19, 0.0575, 0.117, 0.0925],
            [0.00798, 0.00798, 0.00342, 0.0],
        ),
    ];
    let mut ms = Vec::new();
    for (scene, times, errs) in rows {
        for (k, p) in BENCH_PATHS.iter().enumerate() {
            ms.push(measurement(*p, scene, times[k], errs[k]));
        }
    }
    let img = plot(&ms).unwrap();
    assert_eq!((img.width(), img.height()), plot_size(3));
    assert_eq!(
        plot_size(3),
        (2 * PANEL_SIZE.0 + 130, 40 + 2 * PANEL_SIZE.1)
    );
    let legend_x = plot_size(3).0 - 130;
    for (k, c) in PLOT_COLORS.iter().enumerate() {
        let in_chart = img
            .enumerate_pixels()
            .filter(|(x, _, p)| *x < legend_x && p.0 == *c)
            .count();
        assert!(
            in_chart > 3 * 20,
            "path {k}: {in_chart} pixels of its colour"
        );
    }
    let text = img
        .enumerate_pixels()
        .filter(|(x, _, p)| *x >= legend_x && p.0.iter().all(|&v| v < 100))
        .count();
    assert!(text > 100, "legend text: {text} dark pixels");
}

/// Scene names never overlap, however close their points.
#[test]
fn labels_are_placed_apart() {
    let labels = vec![
        ("figure1".to_string(), (300, 400), 50),
        ("many-4".to_string(), (302, 401), 45),
        ("many-16".to_string(), (305, 398), 55),
        ("far".to_string(), (100, 100), 20),
        ("edge".to_string(), (760, 200), 40),
    ];
    let placed = place_labels(labels.clone(), 15, 770);
    assert_eq!(placed.len(), labels.len());
    let boxes: Vec<(i32, i32, i32)> = placed
        .iter()
        .map(|(n, (x, y))| (*x, *x + labels.iter().find(|l| &l.0 == n).unwrap().2, *y))
        .collect();
    for (i, a) in boxes.iter().enumerate() {
        for b in &boxes[i + 1..] {
            let overlap = a.0 < b.1 && b.0 < a.1 && (a.2 - b.2).abs() < 15;
            assert!(!overlap, "{a:?} and {b:?} overlap");
        }
    }
    // The name at the right edge goes to the left of its point.
    let edge = placed.iter().find(|(n, _)| n == "edge").unwrap();
    assert!(edge.1 .0 + 40 <= 760);
}

/// A table as `bench` prints it reads back as the same measurements (to
/// the digits printed): `--from-table` plots a run printed earlier.
#[test]
fn a_printed_table_reads_back() {
    let ms = vec![
        measurement(TracePath::Plain, "figure1", 0.0318, 0.00017),
        measurement(TracePath::F64, "many-4096", 9.19, 0.0),
    ];
    let mut text = table_header();
    for m in &ms {
        text.push('\n');
        text.push_str(&table_row(m));
    }
    let back = parse_table(&text).unwrap();
    assert_eq!(back.len(), 2);
    for (a, b) in ms.iter().zip(&back) {
        assert_eq!((&a.scene, &a.path, a.runs), (&b.scene, &b.path, b.runs));
        assert!((a.median_s - b.median_s).abs() < 1e-5);
        assert!((a.mean_abs_diff - b.mean_abs_diff).abs() < 1e-5);
        assert_eq!(a.psnr_db.is_none(), b.psnr_db.is_none());
    }
    let bad = text.replace("31.80", "3x.80");
    assert_ne!(bad, text);
    assert!(parse_table(&bad).unwrap_err().starts_with("line 2:"));
}
