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
