//! Video of the frames: MP4 by piping raw RGBA frames into `ffmpeg` (on
//! PATH) through its stdin, no temporary frame files; or an animated GIF
//! through the image crate (when the file ends in `.gif`). Either is
//! written to a temporary sibling and renamed into place when complete, so
//! an interrupted render leaves no half-written video.
//!
//! ffmpeg encodes with libx264 (`-preset veryfast -crf 20`, yuv420p,
//! `+faststart`) when it has it, else with its own MPEG-4 Part 2 encoder;
//! odd sizes are padded to even (yuv420p needs them).

use super::RenderError;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// What a video file is written as, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    /// `.mp4`: H.264 (or MPEG-4) through ffmpeg.
    Mp4,
    /// `.gif`: animated GIF through the image crate.
    Gif,
}

impl VideoFormat {
    /// The format of `path` (`.mp4` or `.gif`, any case), or why not.
    pub fn of(path: &Path) -> Result<VideoFormat, RenderError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "mp4" => Ok(VideoFormat::Mp4),
            "gif" => Ok(VideoFormat::Gif),
            _ => Err(RenderError::Usage(format!(
                "--video {}: the file must end in .mp4 (through ffmpeg) or .gif",
                path.display()
            ))),
        }
    }
}

/// True when `ffmpeg` runs from PATH.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Checks that a video can be written to `path`: a known extension, and
/// ffmpeg on PATH for MP4. The error says what to do instead.
pub fn check_video_path(path: &Path) -> Result<VideoFormat, RenderError> {
    let format = VideoFormat::of(path)?;
    if format == VideoFormat::Mp4 && !ffmpeg_available() {
        return Err(RenderError::Usage(format!(
            "--video {}: MP4 needs ffmpeg on PATH, and none runs; install ffmpeg \
             (e.g. `apt-get install ffmpeg`) or ask for a .gif instead",
            path.display()
        )));
    }
    Ok(format)
}

/// A new temporary sibling of `path` that keeps its extension
/// ([`crate::output::temporary_file`]; removed when dropped).
fn temporary(path: &Path) -> Result<tempfile::TempPath, RenderError> {
    Ok(crate::output::temporary_file(path, true)?.into_temp_path())
}

/// ffmpeg reading raw RGBA frames from a pipe.
struct FfmpegPipe {
    child: Option<Child>,
    stdin: Option<BufWriter<ChildStdin>>,
    stderr: Option<std::thread::JoinHandle<String>>,
    tmp: tempfile::TempPath,
    path: PathBuf,
}

impl FfmpegPipe {
    fn start(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, RenderError> {
        let tmp = temporary(path)?;
        let has_x264 = Command::new("ffmpeg")
            .args(["-hide_banner", "-encoders"])
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).contains(" libx264 "))
            .unwrap_or(false);
        let codec: &[&str] = if has_x264 {
            &["-c:v", "libx264", "-preset", "veryfast", "-crf", "20"]
        } else {
            &["-c:v", "mpeg4", "-q:v", "3"]
        };
        let mut command = Command::new("ffmpeg");
        command
            .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{width}x{height}")])
            .args(["-framerate", &format!("{fps}")])
            .args(["-i", "pipe:0"])
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
            .args(codec)
            .args([
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ])
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        // -nostdin keeps ffmpeg from reading keys from the terminal; the
        // frames still come through `pipe:0`.
        let mut child = command
            .spawn()
            .map_err(|e| RenderError::Ffmpeg(format!("cannot start ffmpeg: {e}")))?;
        let stdin = child
            .stdin
            .take()
            .map(|s| BufWriter::with_capacity(1 << 20, s));
        let stderr = child.stderr.take().map(|mut s| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = std::io::Read::read_to_string(&mut s, &mut text);
                text
            })
        });
        Ok(FfmpegPipe {
            child: Some(child),
            stdin,
            stderr,
            tmp,
            path: path.to_path_buf(),
        })
    }

    fn stderr_text(&mut self) -> String {
        self.stderr
            .take()
            .and_then(|h| h.join().ok())
            .map(|t| t.trim().lines().last().unwrap_or("").to_string())
            .unwrap_or_default()
    }

    fn push(&mut self, rgba: &[u8]) -> Result<(), RenderError> {
        let Some(stdin) = self.stdin.as_mut() else {
            return Err(RenderError::Ffmpeg("ffmpeg's input is closed".into()));
        };
        if let Err(e) = stdin.write_all(rgba) {
            self.stdin = None;
            if let Some(mut child) = self.child.take() {
                let _ = child.kill();
                let _ = child.wait();
            }
            let detail = self.stderr_text();
            return Err(RenderError::Ffmpeg(format!(
                "writing a frame to ffmpeg: {e}{}",
                if detail.is_empty() {
                    String::new()
                } else {
                    format!(" ({detail})")
                }
            )));
        }
        Ok(())
    }

    fn finish(mut self) -> Result<(), RenderError> {
        if let Some(mut stdin) = self.stdin.take() {
            stdin
                .flush()
                .map_err(|e| RenderError::Ffmpeg(format!("writing to ffmpeg: {e}")))?;
        }
        let status = match self.child.take() {
            Some(mut child) => child
                .wait()
                .map_err(|e| RenderError::Ffmpeg(format!("waiting for ffmpeg: {e}")))?,
            None => return Err(RenderError::Ffmpeg("ffmpeg is gone".into())),
        };
        let detail = self.stderr_text();
        if !status.success() {
            return Err(RenderError::Ffmpeg(format!(
                "ffmpeg failed ({status}){}",
                if detail.is_empty() {
                    String::new()
                } else {
                    format!(": {detail}")
                }
            )));
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|source| RenderError::Io {
            path: self.path.display().to_string(),
            source,
        })
    }
}

impl Drop for FfmpegPipe {
    fn drop(&mut self) {
        // Unfinished (an error elsewhere): stop ffmpeg and remove its file.
        self.stdin = None;
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// An animated GIF being written.
struct GifWriter {
    encoder: Option<image::codecs::gif::GifEncoder<BufWriter<std::fs::File>>>,
    tmp: tempfile::TempPath,
    path: PathBuf,
    width: u32,
    height: u32,
    fps: f64,
    frames: u64,
}

/// Colour quantisation speed of the GIF encoder (1 best .. 30 fastest):
/// the fastest, about 50 ms a 1280 x 720 frame here, and these flat-shaded
/// frames of few colours quantise well even so.
pub const GIF_SPEED: i32 = 30;

impl GifWriter {
    fn start(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, RenderError> {
        if width > u16::MAX as u32 || height > u16::MAX as u32 {
            return Err(RenderError::Usage(format!(
                "--video {}: a GIF is at most 65535 x 65535 pixels",
                path.display()
            )));
        }
        let tmp = temporary(path)?;
        let file = std::fs::File::create(&tmp).map_err(|source| RenderError::Io {
            path: tmp.display().to_string(),
            source,
        })?;
        let mut encoder =
            image::codecs::gif::GifEncoder::new_with_speed(BufWriter::new(file), GIF_SPEED);
        encoder
            .set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| RenderError::Encode {
                what: "GIF".into(),
                message: e.to_string(),
            })?;
        Ok(GifWriter {
            encoder: Some(encoder),
            tmp,
            path: path.to_path_buf(),
            width,
            height,
            fps,
            frames: 0,
        })
    }

    /// Delay of frame `k` in centiseconds (GIF's unit), rounded so that the
    /// running total tracks `k / fps`.
    fn delay_cs(&self, k: u64) -> u32 {
        let at = |k: u64| (100.0 * k as f64 / self.fps).round() as u64;
        (at(k + 1) - at(k)).max(1) as u32
    }

    fn push(&mut self, rgba: &[u8]) -> Result<(), RenderError> {
        let delay = image::Delay::from_numer_denom_ms(10 * self.delay_cs(self.frames), 1);
        let Some(encoder) = self.encoder.as_mut() else {
            return Err(RenderError::Encode {
                what: "GIF".into(),
                message: "the encoder is closed".into(),
            });
        };
        let buffer = image::RgbaImage::from_raw(self.width, self.height, rgba.to_vec())
            .ok_or_else(|| RenderError::Encode {
                what: "GIF".into(),
                message: format!(
                    "{} bytes for a {} x {} frame",
                    rgba.len(),
                    self.width,
                    self.height
                ),
            })?;
        encoder
            .encode_frame(image::Frame::from_parts(buffer, 0, 0, delay))
            .map_err(|e| RenderError::Encode {
                what: "GIF".into(),
                message: e.to_string(),
            })?;
        self.frames += 1;
        Ok(())
    }

    fn finish(mut self) -> Result<(), RenderError> {
        // The encoder writes the trailer and flushes when dropped, and
        // cannot report a failure then: check the file ends in the GIF
        // trailer byte instead.
        drop(self.encoder.take());
        let result = self.complete();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result
    }

    fn complete(&self) -> Result<(), RenderError> {
        let io = |source| RenderError::Io {
            path: self.tmp.display().to_string(),
            source,
        };
        let bytes = std::fs::read(&self.tmp).map_err(io)?;
        if bytes.last() != Some(&0x3B) {
            return Err(RenderError::Encode {
                what: format!("GIF {}", self.path.display()),
                message: "the file was not completed (disk full?)".into(),
            });
        }
        std::fs::File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(io)?;
        std::fs::rename(&self.tmp, &self.path).map_err(|source| RenderError::Io {
            path: self.path.display().to_string(),
            source,
        })
    }
}

impl Drop for GifWriter {
    fn drop(&mut self) {
        if self.encoder.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A video being written, frame by frame.
pub struct VideoWriter {
    sink: Sink,
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: VideoFormat,
}

enum Sink {
    Mp4(FfmpegPipe),
    Gif(GifWriter),
}

impl std::fmt::Debug for VideoWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VideoWriter")
            .field("path", &self.path)
            .field("format", &self.format)
            .finish()
    }
}

impl VideoWriter {
    /// Starts a video of `width` x `height` frames at `fps` into `path`
    /// (`.mp4` or `.gif`).
    pub fn create(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, RenderError> {
        let format = check_video_path(path)?;
        let sink = match format {
            VideoFormat::Mp4 => Sink::Mp4(FfmpegPipe::start(path, width, height, fps)?),
            VideoFormat::Gif => Sink::Gif(GifWriter::start(path, width, height, fps)?),
        };
        Ok(VideoWriter {
            sink,
            path: path.to_path_buf(),
            format,
        })
    }

    /// Appends one RGBA8 frame.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), RenderError> {
        match &mut self.sink {
            Sink::Mp4(p) => p.push(rgba),
            Sink::Gif(g) => g.push(rgba),
        }
    }

    /// Completes the file and moves it into place.
    pub fn finish(self) -> Result<(), RenderError> {
        match self.sink {
            Sink::Mp4(p) => p.finish(),
            Sink::Gif(g) => g.finish(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(
            VideoFormat::of(Path::new("a/wave.mp4")).ok(),
            Some(VideoFormat::Mp4)
        );
        assert_eq!(
            VideoFormat::of(Path::new("wave.GIF")).ok(),
            Some(VideoFormat::Gif)
        );
        let e = VideoFormat::of(Path::new("wave.avi"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(".mp4") && e.contains(".gif"), "{e}");
    }

    #[test]
    fn gif_frames_keep_time() {
        let dir = std::env::temp_dir().join(format!("braidworm-gif-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.gif");
        let mut video = VideoWriter::create(&path, 8, 6, 15.0).unwrap();
        for k in 0..15u8 {
            let frame: Vec<u8> = (0..8 * 6).flat_map(|_| [k * 16, 100, 200, 255]).collect();
            video.push(&frame).unwrap();
        }
        video.finish().unwrap();
        use image::AnimationDecoder;
        let file = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
        let frames = image::codecs::gif::GifDecoder::new(file)
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        assert_eq!(frames.len(), 15);
        let total_ms: u32 = frames
            .iter()
            .map(|f| {
                let (n, d) = f.delay().numer_denom_ms();
                n / d
            })
            .sum();
        assert_eq!(total_ms, 1000, "15 frames at 15 fps last one second");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
