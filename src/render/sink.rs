//! Encoding off the render thread: a worker thread receives finished frames
//! through a bounded channel ([`CHANNEL_FRAMES`] deep, so a slow encoder
//! holds the renderer back instead of piling frames up in memory), draws
//! their overlay, writes `frame_00000.png`, ... and feeds the video.
//!
//! The first error stops the worker; the next [`FrameSink::send`] or
//! [`FrameSink::finish`] returns it.

use super::overlay::{self, Overlay};
use super::png::{frame_name, write_png};
use super::video::VideoWriter;
use super::RenderError;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Frames that may wait for the encoder.
pub const CHANNEL_FRAMES: usize = 3;

/// One finished frame on its way to the files.
#[derive(Debug, Clone)]
pub struct FrameJob {
    /// Frame number (names the PNG).
    pub index: u64,
    /// RGBA8 pixels, `width * height * 4` bytes.
    pub pixels: Vec<u8>,
    /// Drawn over the pixels before encoding.
    pub overlay: Overlay,
}

/// What the worker did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SinkStats {
    /// Frames written.
    pub frames: u64,
    /// Time the worker spent on overlays, PNGs and the video, s.
    pub busy: Duration,
}

/// The encoding worker.
#[derive(Debug)]
pub struct FrameSink {
    sender: Option<SyncSender<FrameJob>>,
    worker: Option<JoinHandle<Result<SinkStats, RenderError>>>,
}

struct Worker {
    frames_dir: Option<PathBuf>,
    video: Option<VideoWriter>,
    width: u32,
    height: u32,
}

impl Worker {
    fn run(mut self, jobs: Receiver<FrameJob>) -> Result<SinkStats, RenderError> {
        let mut stats = SinkStats::default();
        for mut job in jobs {
            let started = Instant::now();
            if job.pixels.len() != (self.width as usize) * (self.height as usize) * 4 {
                return Err(RenderError::Encode {
                    what: format!("frame {}", job.index),
                    message: format!("{} bytes of pixels", job.pixels.len()),
                });
            }
            if !job.overlay.is_empty() {
                overlay::draw(&mut job.pixels, self.width, self.height, &job.overlay);
            }
            if let Some(dir) = &self.frames_dir {
                write_png(
                    &dir.join(frame_name(job.index)),
                    &job.pixels,
                    self.width,
                    self.height,
                )?;
            }
            if let Some(video) = self.video.as_mut() {
                video.push(&job.pixels)?;
            }
            stats.frames += 1;
            stats.busy += started.elapsed();
        }
        let started = Instant::now();
        if let Some(video) = self.video.take() {
            video.finish()?;
        }
        stats.busy += started.elapsed();
        Ok(stats)
    }
}

impl FrameSink {
    /// Starts the worker: PNG frames into `frames_dir` (if any) and a video
    /// (if any) of `width` x `height` frames.
    pub fn start(
        frames_dir: Option<&Path>,
        video: Option<VideoWriter>,
        width: u32,
        height: u32,
    ) -> Result<Self, RenderError> {
        let (sender, receiver) = sync_channel::<FrameJob>(CHANNEL_FRAMES);
        let worker = Worker {
            frames_dir: frames_dir.map(Path::to_path_buf),
            video,
            width,
            height,
        };
        let handle = std::thread::Builder::new()
            .name("braidworm-encode".into())
            .spawn(move || worker.run(receiver))
            .map_err(|e| RenderError::Encode {
                what: "the encoding thread".into(),
                message: e.to_string(),
            })?;
        Ok(FrameSink {
            sender: Some(sender),
            worker: Some(handle),
        })
    }

    /// Hands a frame to the worker (waits while the channel is full).
    pub fn send(&mut self, job: FrameJob) -> Result<(), RenderError> {
        let sent = match &self.sender {
            Some(s) => s.send(job).is_ok(),
            None => false,
        };
        if sent {
            Ok(())
        } else {
            // The worker stopped: its result says why.
            self.sender = None;
            match self.join() {
                Err(e) => Err(e),
                Ok(_) => Err(RenderError::Encode {
                    what: "frames".into(),
                    message: "the encoding thread stopped".into(),
                }),
            }
        }
    }

    fn join(&mut self) -> Result<SinkStats, RenderError> {
        match self.worker.take() {
            Some(handle) => handle.join().map_err(|_| RenderError::Encode {
                what: "frames".into(),
                message: "the encoding thread panicked".into(),
            })?,
            None => Err(RenderError::Encode {
                what: "frames".into(),
                message: "the encoding thread already stopped".into(),
            }),
        }
    }

    /// Waits for every frame to be written and the video to be completed.
    pub fn finish(mut self) -> Result<SinkStats, RenderError> {
        self.sender = None;
        self.join()
    }
}

impl Drop for FrameSink {
    fn drop(&mut self) {
        self.sender = None;
        if let Some(handle) = self.worker.take() {
            let _ = handle.join();
        }
    }
}
