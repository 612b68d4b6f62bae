//! The offscreen target, in two layers composited into one image:
//!
//! - the **robot layer**: a multisampled colour texture (4x MSAA where the
//!   adapter offers it) and depth buffer, cleared to transparent black and
//!   resolved into a single-sampled texture (premultiplied colour, alpha =
//!   coverage);
//! - the **image**: single-sampled colour and depth; the background (sky,
//!   ground, the pipe's far wall) is drawn into it first, then the robot
//!   layer is laid over it, then the pipe's near wall.
//!
//! Why two layers: on llvmpipe every sample of a multisampled attachment
//! costs nearly as much as a pixel, and the ground covers the whole image,
//! while its grid is anti-aliased in its shader anyway; only the thin
//! strands need MSAA. The robot always lies above the ground and inside
//! the pipe, so the layers need no shared depth.
//!
//! wgpu copies a texture into a buffer only with rows padded to
//! [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`] (256) bytes; [`padded_bytes_per_row`]
//! computes the padded row and [`unpad_rows`] drops the padding before the
//! pixels go to an encoder.

use super::pipeline::{COLOUR_FORMAT, DEPTH_FORMAT};
use crate::gpu::{GpuContext, GpuError};

/// Bytes of one row of an RGBA8 image `width` pixels wide, padded to wgpu's
/// copy alignment (256 bytes).
pub fn padded_bytes_per_row(width: u32) -> u32 {
    let unpadded = width * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// Copies `height` rows of `width * 4` bytes out of `padded` (rows
/// `padded_row` bytes apart) into a tight buffer.
pub fn unpad_rows(padded: &[u8], width: u32, height: u32, padded_row: u32) -> Vec<u8> {
    let row = (width * 4) as usize;
    let mut out = Vec::with_capacity(row * height as usize);
    for y in 0..height as usize {
        let start = y * padded_row as usize;
        out.extend_from_slice(&padded[start..start + row]);
    }
    out
}

/// The textures and read-back buffer of one frame size.
#[derive(Debug)]
pub struct RenderTarget {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Samples per pixel of the robot layer (4, or 1 without MSAA support).
    pub samples: u32,
    /// The robot layer's multisampled colour (None when `samples == 1`).
    robot_msaa: Option<wgpu::TextureView>,
    /// The robot layer, resolved (or drawn directly when `samples == 1`).
    robot_view: wgpu::TextureView,
    /// The robot layer's depth (`samples` samples).
    robot_depth: wgpu::TextureView,
    /// The image (read back).
    image: wgpu::Texture,
    image_view: wgpu::TextureView,
    /// The image's depth (background and the pipe's near wall).
    image_depth: wgpu::TextureView,
    /// `(padded_bytes_per_row * height,)` bytes.
    readback: wgpu::Buffer,
    padded_row: u32,
}

fn clear_colour(c: wgpu::Color) -> wgpu::LoadOp<wgpu::Color> {
    wgpu::LoadOp::Clear(c)
}

impl RenderTarget {
    /// A `width` x `height` target whose robot layer has `samples` samples per pixel.
    pub fn new(ctx: &GpuContext, width: u32, height: u32, samples: u32) -> Result<Self, GpuError> {
        let max = ctx.limits.max_texture_dimension_2d;
        GpuContext::check_limit("image width (pixels)", width as u64, max as u64)?;
        GpuContext::check_limit("image height (pixels)", height as u64, max as u64)?;
        if width == 0 || height == 0 {
            return Err(GpuError::Mismatch(format!(
                "an image of {width} x {height} pixels has no pixels"
            )));
        }
        let device = &ctx.device;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let view = |label: &str, format, samples, usage: wgpu::TextureUsages| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size,
                    mip_level_count: 1,
                    sample_count: samples,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let robot_msaa = (samples > 1).then(|| {
            view(
                "braidworm:render-robot-msaa:texture",
                COLOUR_FORMAT,
                samples,
                attachment,
            )
        });
        let robot_view = view(
            "braidworm:render-robot:texture",
            COLOUR_FORMAT,
            1,
            attachment | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let robot_depth = view(
            "braidworm:render-robot-depth:texture",
            DEPTH_FORMAT,
            samples,
            attachment,
        );
        let image = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("braidworm:render-image:texture"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOUR_FORMAT,
            usage: attachment | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let image_view = image.create_view(&wgpu::TextureViewDescriptor::default());
        let image_depth = view(
            "braidworm:render-image-depth:texture",
            DEPTH_FORMAT,
            1,
            attachment,
        );
        let padded_row = padded_bytes_per_row(width);
        let bytes = padded_row as u64 * height as u64;
        GpuContext::check_limit(
            "read-back buffer size (bytes)",
            bytes,
            ctx.limits.max_buffer_size,
        )?;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("braidworm:render-readback:buffer"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ctx.take_error()?;
        Ok(RenderTarget {
            width,
            height,
            samples,
            robot_msaa,
            robot_view,
            robot_depth,
            image,
            image_view,
            image_depth,
            readback,
            padded_row,
        })
    }

    /// The resolved robot layer, for the composite pass to read.
    pub fn robot_layer(&self) -> &wgpu::TextureView {
        &self.robot_view
    }

    /// The background pass: the image cleared to `sky`, its depth cleared.
    pub fn background_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        sky: wgpu::Color,
    ) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("braidworm:render-background:pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.image_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: clear_colour(sky),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.image_depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// The robot pass: the multisampled layer cleared to transparent black,
    /// resolved at the end of the pass.
    pub fn robot_pass<'e>(&self, encoder: &'e mut wgpu::CommandEncoder) -> wgpu::RenderPass<'e> {
        let transparent = clear_colour(wgpu::Color::TRANSPARENT);
        let colour = match &self.robot_msaa {
            Some(msaa) => wgpu::RenderPassColorAttachment {
                view: msaa,
                depth_slice: None,
                resolve_target: Some(&self.robot_view),
                ops: wgpu::Operations {
                    load: transparent,
                    store: wgpu::StoreOp::Discard,
                },
            },
            None => wgpu::RenderPassColorAttachment {
                view: &self.robot_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: transparent,
                    store: wgpu::StoreOp::Store,
                },
            },
        };
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("braidworm:render-robot:pass"),
            color_attachments: &[Some(colour)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.robot_depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// The composite pass: onto the image (kept) with the background's
    /// depth (read, for the pipe's near wall).
    pub fn composite_pass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
    ) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("braidworm:render-composite:pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.image_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.image_depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// Records the copy of the resolved image into the read-back buffer.
    pub fn encode_copy(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.image,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for submission `index`, maps the read-back buffer and returns
    /// the image's RGBA bytes without row padding.
    pub fn read(
        &self,
        ctx: &GpuContext,
        index: wgpu::SubmissionIndex,
    ) -> Result<Vec<u8>, GpuError> {
        ctx.map_read_blocking(&self.readback, index, "rendered frame")?;
        let pixels = {
            let view = self
                .readback
                .get_mapped_range(..)
                .map_err(|e| GpuError::ReadBack {
                    what: "rendered frame",
                    reason: e.to_string(),
                })?;
            unpad_rows(&view, self.width, self.height, self.padded_row)
        };
        self.readback.unmap();
        ctx.take_error()?;
        Ok(pixels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes_and_unpadded_exactly() {
        assert_eq!(padded_bytes_per_row(64), 256);
        assert_eq!(padded_bytes_per_row(65), 512);
        assert_eq!(padded_bytes_per_row(1280), 5120);
        assert_eq!(padded_bytes_per_row(1), 256);
        let (w, h) = (3u32, 2u32);
        let row = padded_bytes_per_row(w);
        let mut padded = vec![0xEEu8; (row * h) as usize];
        for y in 0..h {
            for x in 0..w * 4 {
                padded[(y * row + x) as usize] = (10 * y + x) as u8;
            }
        }
        let tight = unpad_rows(&padded, w, h, row);
        assert_eq!(tight.len(), 24);
        assert_eq!(&tight[..12], &(0..12).collect::<Vec<u8>>()[..]);
        assert_eq!(&tight[12..], &(10..22).collect::<Vec<u8>>()[..]);
    }
}
