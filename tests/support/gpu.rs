//! One GPU device (and the kernels compiled on it) per test binary, and the
//! skip-or-fail rule: without an adapter a GPU test prints "skipped: no GPU
//! adapter" and passes, unless `BRAIDWORM_REQUIRE_GPU=1`, which turns a
//! missing adapter into a failure.

use braidworm::gpu::{GpuContext, GpuKernels};
use std::sync::{Arc, OnceLock};

/// An open device and the kernels compiled on it.
pub type GpuPair = (Arc<GpuContext>, Arc<GpuKernels>);

/// `Some(found)`, or `None` after printing the skip line (a panic under
/// `BRAIDWORM_REQUIRE_GPU=1`).
fn or_skip<T: Clone>(found: &Result<T, String>) -> Option<T> {
    match found {
        Ok(found) => Some(found.clone()),
        Err(reason) => {
            if std::env::var("BRAIDWORM_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("BRAIDWORM_REQUIRE_GPU=1 but no usable GPU adapter: {reason}");
            }
            println!("skipped: no GPU adapter ({reason})");
            None
        }
    }
}

fn open_context() -> &'static Result<Arc<GpuContext>, String> {
    static CONTEXT: OnceLock<Result<Arc<GpuContext>, String>> = OnceLock::new();
    CONTEXT.get_or_init(|| {
        // (every test of a binary waits here, so nothing reads the
        // environment while this sets NODEVICE_SELECT)
        braidworm::gpu::context::quiet_headless_vulkan();
        let ctx = GpuContext::new().map_err(|e| e.to_string())?;
        eprintln!("GPU tests on {}", ctx.describe());
        Ok(Arc::new(ctx))
    })
}

/// The device of this test binary, or `None` (after the skip line) when
/// there is no adapter.
pub fn context() -> Option<Arc<GpuContext>> {
    or_skip(open_context())
}

/// The device and compiled kernels of this test binary, or `None` (after
/// the skip line) when there is no adapter.
pub fn gpu() -> Option<GpuPair> {
    static GPU: OnceLock<Result<GpuPair, String>> = OnceLock::new();
    let found = GPU.get_or_init(|| {
        let ctx = open_context().clone()?;
        let kernels = GpuKernels::new(&ctx).map_err(|e| e.to_string())?;
        Ok((ctx, Arc::new(kernels)))
    });
    or_skip(found)
}
