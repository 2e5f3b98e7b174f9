//! The trajectory CSV reader rejects every malformed file with the line and the column,
//! and the writer/reader pair round-trips the paper's format exactly.

use std::path::Path;

use spinsat_scenario::{CsvStream, Trajectory, TrajectoryError, csv_header};

fn good_csv(rows: usize) -> String {
    let header = csv_header(1, true);
    let mut s = header.join(",") + "\n";
    for r in 0..rows {
        let vals: Vec<String> = (0..header.len())
            .map(|c| {
                if c == 0 {
                    format!("{}", r as f64 * 0.001)
                } else {
                    format!("{}", (c as f64) * 0.5)
                }
            })
            .collect();
        s += &(vals.join(",") + "\n");
    }
    s
}

fn read(text: &str) -> Result<Trajectory, TrajectoryError> {
    Trajectory::read_csv_from(text.as_bytes(), Path::new("t.csv"))
}

#[test]
fn reads_a_well_formed_file() {
    let t = read(&good_csv(3)).unwrap();
    assert_eq!(t.samples.len(), 3);
    assert_eq!(t.n_ips(), 1);
    assert!(t.has_hinges());
    assert_eq!(t.samples[2].t_s, 0.002);
}

#[test]
fn rejects_malformed_files_naming_line_and_column() {
    let good = good_csv(3);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "missing column",
            good.replacen("md_y", "md_yy", 1),
            "missing column `md_y`",
        ),
        (
            "non-numeric cell",
            good.replacen("\n0.001,0.5,", "\n0.001,abc,", 1),
            "line 3, column `sat_rx`: `abc`",
        ),
        (
            "NaN cell",
            good.replacen("\n0.001,0.5,", "\n0.001,NaN,", 1),
            "line 3, column `sat_rx`",
        ),
        (
            "ragged row",
            good.replacen("\n0.001,0.5,", "\n0.001,", 1),
            "line 3 has 35 fields, the header has 36",
        ),
        (
            "non-increasing time",
            good.replacen("\n0.002,", "\n0.001,", 1),
            "line 4, column `t`",
        ),
        ("no rows", csv_header(1, false).join(",") + "\n", "no rows"),
        (
            "not a trajectory",
            "a,b,c\n1,2,3\n".into(),
            "missing column `t`",
        ),
    ];
    for (what, text, needle) in cases {
        let err = read(&text).expect_err(what).to_string();
        assert!(err.starts_with("t.csv"), "{what}: {err}");
        assert!(err.contains(needle), "{what}: `{err}` lacks `{needle}`");
    }
}

#[test]
fn file_round_trip_is_bit_exact_and_atomic() {
    let dir = tempfile_dir();
    let path = dir.join("t.csv");
    let t = read(&good_csv(4)).unwrap();
    t.write_csv(&path).unwrap();
    let back = Trajectory::read_csv(&path).unwrap();
    assert_eq!(t, back);
    // A failing write leaves the old file intact.
    let mut bad = t.clone();
    bad.samples[1].fd_n.x = f64::NAN;
    let err = bad.write_csv(&path).unwrap_err();
    assert!(err.to_string().contains("fd_x"), "{err}");
    assert_eq!(Trajectory::read_csv(&path).unwrap(), t);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name() != "t.csv")
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn streamed_file_equals_the_whole_write_and_appears_only_when_finished() {
    let dir = std::env::temp_dir().join(format!("spinsat-csv-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let whole = dir.join("whole.csv");
    let streamed = dir.join("streamed.csv");
    let t = read(&good_csv(7)).unwrap();
    t.write_csv(&whole).unwrap();
    let mut out = CsvStream::create(&streamed).unwrap();
    for rows in t.samples.chunks(3) {
        out.push(rows).unwrap();
    }
    assert!(!streamed.exists(), "the file appears only at finish");
    out.finish().unwrap();
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&streamed).unwrap()
    );
    // Time must increase across pushes, and an abandoned stream leaves the old file.
    let mut out = CsvStream::create(&streamed).unwrap();
    out.push(&t.samples[2..4]).unwrap();
    let err = out.push(&t.samples[1..2]).unwrap_err().to_string();
    assert!(err.contains("time does not increase"), "{err}");
    drop(out);
    assert_eq!(Trajectory::read_csv(&streamed).unwrap(), t);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .collect();
    assert_eq!(names.len(), 2, "temporary files left: {names:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

fn tempfile_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("spinsat-csv-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
