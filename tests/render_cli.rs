//! `braidworm render` end to end: frames and an MP4 (ffprobe counts its
//! frames), a GIF without ffmpeg, the grid, `run --snapshot`; bad arguments
//! exit with code 2 and one line on stderr before anything is simulated.
//!
//! The rendering tests need a GPU adapter (lavapipe in CI): without one they
//! print "skipped: no GPU adapter" and pass, unless `BRAIDWORM_REQUIRE_GPU=1`.
//! The MP4 test needs ffmpeg and ffprobe on PATH (`.ci/run` installs them);
//! without them it prints "skipped: no ffmpeg" and passes.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use support::cli::{braidworm, run, run_ok};
use support::files::{assert_no_hidden_files, files_in, fresh_dir, temp_dir};

/// True when a GPU adapter opens; else prints the skip line (or panics
/// under BRAIDWORM_REQUIRE_GPU=1).
fn have_gpu() -> bool {
    support::gpu::context().is_some()
}

fn tool_runs(name: &str) -> bool {
    Command::new(name)
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The frame files `frame_*.png` in `dir`, sorted.
fn frames_in(dir: &Path) -> Vec<String> {
    files_in(dir)
        .into_iter()
        .filter(|n| n.starts_with("frame_") && n.ends_with(".png"))
        .collect()
}

/// A folder with nothing in it, to stand for a PATH without ffmpeg.
fn empty_path(name: &str) -> PathBuf {
    fresh_dir(&format!("{name}-empty-path"))
}

#[test]
fn four_seconds_at_15_fps_give_60_frames_and_a_playable_mp4() {
    if !have_gpu() {
        return;
    }
    if !(tool_runs("ffmpeg") && tool_runs("ffprobe")) {
        println!("skipped: no ffmpeg/ffprobe on PATH");
        return;
    }
    let out = temp_dir("mp4");
    let video = out.join("wave.mp4");
    let started = Instant::now();
    let result = run(braidworm()
        .args(["render", "--duration", "4", "--fps", "15", "--out"])
        .arg(&out)
        .arg("--video")
        .arg(&video));
    println!(
        "{}(wall {:.1} s)",
        result.stdout,
        started.elapsed().as_secs_f64()
    );
    result.ok();
    let frames = frames_in(&out);
    assert_eq!(frames.len(), 60, "{frames:?}");
    assert_eq!(frames[0], "frame_00000.png");
    assert_eq!(frames[59], "frame_00059.png");
    let first = image::open(out.join(&frames[0])).unwrap();
    assert_eq!((first.width(), first.height()), (1280, 720));
    let probe = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=nb_read_frames,codec_name,width,height",
            "-of",
            "default=noprint_wrappers=1",
        ])
        .arg(&video)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&probe.stdout);
    println!("ffprobe: {report}");
    assert!(
        probe.status.success(),
        "{}",
        String::from_utf8_lossy(&probe.stderr)
    );
    assert!(report.contains("nb_read_frames=60"), "{report}");
    assert!(report.contains("width=1280") && report.contains("height=720"));
    // nothing half-written is left behind
    assert_no_hidden_files(&out);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn without_ffmpeg_a_gif_is_written_and_an_mp4_is_refused() {
    let path = empty_path("gif");
    // MP4 without ffmpeg: a clear error, code 2, before anything runs
    let out = temp_dir("no-ffmpeg");
    let refused = run(braidworm()
        .env("PATH", &path)
        .args(["render", "--duration", "1", "--out"])
        .arg(&out)
        .arg("--video")
        .arg(out.join("wave.mp4")));
    let line = refused.refused();
    assert!(line.contains("ffmpeg") && line.contains(".gif"), "{line}");
    assert!(frames_in(&out).is_empty());
    if !have_gpu() {
        return;
    }
    let out = temp_dir("gif");
    let gif = out.join("wave.gif");
    let result = run(braidworm()
        .env("PATH", &path)
        .args([
            "render",
            "--duration",
            "1",
            "--fps",
            "10",
            "--width",
            "320",
            "--height",
            "180",
            "--backend",
            "cpu",
            "--overlay",
            "--out",
        ])
        .arg(&out)
        .arg("--video")
        .arg(&gif));
    println!("{}", result.stdout);
    result.ok();
    assert_eq!(frames_in(&out).len(), 10);
    use image::AnimationDecoder;
    let file = std::io::BufReader::new(std::fs::File::open(&gif).unwrap());
    let frames = image::codecs::gif::GifDecoder::new(file)
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 10);
    assert_eq!(frames[0].buffer().dimensions(), (320, 180));
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&path);
}

#[test]
fn bad_arguments_exit_with_code_2_and_one_line_before_simulating() {
    let base = fresh_dir("bad");
    let file = base.join("a-file");
    std::fs::write(&file, b"not a folder").unwrap();
    let out = base.join("out");
    let out_s = out.to_string_lossy().into_owned();
    let under_file = file.join("frames").to_string_lossy().into_owned();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--width", "0", "--out", &out_s], "--width"),
        (vec!["--height", "0", "--out", &out_s], "--height"),
        (
            vec!["--camera", "fisheye", "--out", &out_s],
            "side, iso, top, follow",
        ),
        (vec!["--out", &under_file], "--out"),
        (vec!["--fps", "0", "--out", &out_s], "--fps"),
        (vec!["--duration", "-1", "--out", &out_s], "--duration"),
        (vec!["--fov-deg", "0", "--out", &out_s], "--fov-deg"),
        (vec!["--video", "wave.avi", "--out", &out_s], ".mp4"),
        (
            vec!["--set", "geometry.alpha_deg=200", "--out", &out_s],
            "geometry.alpha_deg",
        ),
        (
            vec!["--grid", "--variant", "geometry.alpha_deg", "--out", &out_s],
            "KEY=VALUE",
        ),
        (vec!["--pipe", "-0.1", "--out", &out_s], "--pipe"),
        (
            vec!["--pipe", "0.1", "--no-pipe", "--out", &out_s],
            "--no-pipe",
        ),
        // the prototype is in no pipe route
        (
            vec!["--camera", "follow-route", "--out", &out_s],
            "follow-route: scenario \"prototype\" has no pipe route",
        ),
        (vec!["--no-frames", "--out", &out_s], "--video"),
    ];
    for (args, expected) in cases {
        let started = Instant::now();
        let result = run(braidworm().arg("render").args(&args));
        let line = result.refused();
        assert!(line.contains(expected), "{args:?}: {line}");
        // refused before the simulation: quick, and no frame written
        assert!(
            started.elapsed().as_secs_f64() < 20.0,
            "{args:?} took {:?}",
            started.elapsed()
        );
        assert!(frames_in(&out).is_empty(), "{args:?} wrote frames");
    }
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn the_grid_renders_the_built_in_comparison() {
    if !have_gpu() {
        return;
    }
    let out = temp_dir("grid");
    let result = run_ok(
        braidworm()
            .args([
                "render",
                "--grid",
                "--duration",
                "0.2",
                "--fps",
                "10",
                "--width",
                "480",
                "--height",
                "270",
                "--camera",
                "side",
                "--overlay",
                "--backend",
                "cpu",
                "--out",
            ])
            .arg(&out),
    );
    let stdout = &result.stdout;
    println!("{stdout}");
    assert!(stdout.contains("3 variants"), "{stdout}");
    assert_eq!(frames_in(&out).len(), 2);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn run_snapshot_saves_the_final_frame() {
    let out = temp_dir("snapshot");
    // a bad snapshot name is refused first
    let refused = run(braidworm()
        .args([
            "run",
            "--duration",
            "4.1",
            "--snapshot",
            "final.jpg",
            "--out",
        ])
        .arg(&out));
    let line = refused.refused();
    assert!(line.contains(".png"), "{line}");
    if !have_gpu() {
        return;
    }
    let snapshot = out.join("final.png");
    run_ok(
        braidworm()
            .args(["run", "--duration", "0.2", "--backend", "cpu"])
            // a fast wave: one cycle within 0.2 s, which `run` requires
            .args(["--set", "solver.warmup_cycles=0"])
            .args(["--set", "actuation.wave_speed=1.6", "--out"])
            .arg(&out)
            .arg("--snapshot")
            .arg(&snapshot),
    );
    let img = image::open(&snapshot).unwrap();
    assert_eq!((img.width(), img.height()), (1280, 720));
    let _ = std::fs::remove_dir_all(&out);
}

/// `render elbow_90 --camera follow-route`: the route's wall is drawn (a
/// frame differs from the same frame with `--no-pipe` over much of the
/// image, and most of all toward the bend, right of the middle) and the
/// robot stays in the middle of the frame.
#[test]
fn a_route_scenario_draws_its_tube_and_follows_the_route() {
    if !have_gpu() {
        return;
    }
    let base = temp_dir("route");
    let frame = |extra: &[&str], name: &str| {
        let out = base.join(name);
        let result = run_ok(
            braidworm()
                .args(["render", "elbow_90", "--duration", "0.1", "--fps", "10"])
                .args(["--width", "320", "--height", "180", "--backend", "cpu"])
                .args(["--camera", "follow-route"])
                .args(extra)
                .arg("--out")
                .arg(&out),
        );
        assert!(
            result.stdout.contains("follow-route camera"),
            "{}",
            result.stdout
        );
        image::open(out.join("frame_00000.png")).unwrap().to_rgb8()
    };
    let tube = frame(&[], "tube");
    let bare = frame(&["--no-pipe"], "bare");
    let (w, h) = tube.dimensions();
    let changed = |x0: u32, x1: u32| {
        let mut n = 0;
        for y in 0..h {
            for x in x0..x1 {
                let (a, b) = (tube.get_pixel(x, y), bare.get_pixel(x, y));
                let d: i32 = (0..3).map(|k| (a[k] as i32 - b[k] as i32).abs()).sum();
                n += usize::from(d > 30);
            }
        }
        n
    };
    let all = changed(0, w);
    let right = changed(3 * w / 4, w);
    println!(
        "the tube changes {all} of {} pixels, {right} in the right quarter",
        w * h
    );
    assert!(all as f64 > 0.3 * (w * h) as f64, "the tube shows: {all}");
    assert!(
        right as f64 > 0.2 * (w * h / 4) as f64,
        "the bend shows: {right}"
    );
    // the robot (strand blue, in both) is in the middle third
    let blue = |img: &image::RgbImage, x0: u32, x1: u32| {
        (0..h)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y);
                p[2] as i32 > p[0] as i32 + 25
            })
            .count()
    };
    let middle = blue(&bare, w / 3, 2 * w / 3);
    let total = blue(&bare, 0, w);
    println!("strand-blue pixels: {middle} of {total} in the middle third");
    assert!(total > 500 && middle * 2 > total, "{middle} of {total}");
    let _ = std::fs::remove_dir_all(&base);
}
