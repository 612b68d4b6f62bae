//! A minimal rendering program: simulate the paper's prototype for one
//! wave cycle, then draw it headless (no window) into a PNG, with the time,
//! speed and hoop-colour legend over it, and time a few more frames.
//!
//! Run with `cargo run --release --example render_frame [OUT.png]` (needs a
//! GPU adapter; Mesa's lavapipe, `apt-get install mesa-vulkan-drivers`, will
//! do).

use braidworm::render::{overlay, png, render_context, Animator, CameraKind, RenderOptions};
use braidworm::scenario::Scenario;
use braidworm::sim::Simulation;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("frame.png"), PathBuf::from);

    // 1. A simulation of the embedded prototype on the CPU reference, run
    //    for one cycle of its wave so that the hoops are mid-stroke.
    let scenario = Scenario::prototype();
    let mut sim = Simulation::from_scenario(&scenario)?;
    let period = sim.model.robots[0].params.wave.period();
    sim.try_run_for(period)?;

    // 2. A device to draw on. With the GPU backend this would be the
    //    simulation's own device (its node buffer is bound directly); with
    //    the CPU backend it is a new one and the positions are uploaded.
    let ctx = render_context(&sim)?;

    // 3. An animator: a renderer for this model at 1280 x 720 with 4x MSAA,
    //    and a camera rig (here the fixed side view, framing the robot).
    let options = RenderOptions {
        camera: CameraKind::Side,
        overlay: true,
        ..RenderOptions::default()
    };
    let (width, height) = (options.width, options.height);
    let mut animator = Animator::new(ctx, &sim, options)?;

    // 4. One frame: RGBA pixels read back from the GPU; the overlay (text,
    //    legend) is drawn on the CPU afterwards (the CLI does that on its
    //    encoding thread).
    let mut frame = animator.render(&sim)?;
    overlay::draw(&mut frame.pixels, width, height, &frame.overlay);
    png::write_png(&out, &frame.pixels, width, height)?;
    println!("wrote {} (t = {:.2} s)", out.display(), frame.time);

    // 5. How fast frames come: a few more, without encoding.
    let frames = 10;
    let started = std::time::Instant::now();
    for _ in 0..frames {
        animator.render(&sim)?;
    }
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "{frames} frames of {width} x {height} in {seconds:.2} s: {:.1} frames per second (render + read-back)",
        frames as f64 / seconds
    );
    Ok(())
}
