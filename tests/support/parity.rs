//! Comparing a CPU and a GPU [`Simulation`] of the same batch, stepped the
//! same frames: the centre of mass of every frame, and (on a software
//! adapter, where the kernels round like the CPU) the bits of the
//! commands, the sensors and every frame's sensor log.

use braidworm::sim::Simulation;

/// The largest difference of any coordinate of any robot's centre of mass
/// over the frames both sampled, m, after checking that each robot has
/// `frames` samples on both.
#[track_caller]
pub fn worst_com_difference(cpu: &Simulation, gpu: &Simulation, frames: usize) -> f64 {
    let mut worst = 0.0f64;
    for r in 0..cpu.model.robots.len() {
        assert_eq!(cpu.samples[r].len(), frames, "robot {r}: CPU samples");
        assert_eq!(gpu.samples[r].len(), frames, "robot {r}: GPU samples");
        for (a, b) in cpu.samples[r].iter().zip(&gpu.samples[r]) {
            let d = (0..3)
                .map(|i| (a.com[i] - b.com[i]).abs())
                .fold(0.0, f64::max);
            worst = worst.max(d);
        }
    }
    println!("largest centre-of-mass difference, CPU vs GPU: {worst:e} m");
    worst
}

/// The commands, the sensors (as Debug text: a head ring's segment is NaN
/// on both) and every robot's per-frame sensor log (the ring centroids,
/// head and tail positions among them: the trajectories' bits) are equal.
#[track_caller]
pub fn assert_same_control_bits(cpu: &Simulation, gpu: &Simulation) {
    assert_eq!(cpu.state.hoop_command, gpu.state.hoop_command, "commands");
    assert_eq!(
        format!("{:?}", cpu.sensors),
        format!("{:?}", gpu.sensors),
        "sensors"
    );
    for r in 0..cpu.model.robots.len() {
        assert_eq!(
            cpu.sensor_log[r], gpu.sensor_log[r],
            "robot {r}: sensor log"
        );
    }
}
