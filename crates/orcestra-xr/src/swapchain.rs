//! The eye swapchains: one sRGB colour swapchain with two array layers (left, right) and,
//! where the runtime offers a depth format, a matching depth swapchain; each VkImage wrapped
//! as a `wgpu::Texture` the renderer draws into.

use ash::vk::{self, Handle};
use openxr as xr;
use wgpu::hal::{self, api::Vulkan as VkApi};

use crate::error::{XrCall, XrError};

/// Swapchain colour formats orcestra takes, best first, with their wgpu names.
const COLOR_FORMATS: [(vk::Format, wgpu::TextureFormat); 2] = [
    (
        vk::Format::R8G8B8A8_SRGB,
        wgpu::TextureFormat::Rgba8UnormSrgb,
    ),
    (
        vk::Format::B8G8R8A8_SRGB,
        wgpu::TextureFormat::Bgra8UnormSrgb,
    ),
];

/// Depth formats, best first.
const DEPTH_FORMATS: [(vk::Format, wgpu::TextureFormat); 1] =
    [(vk::Format::D32_SFLOAT, wgpu::TextureFormat::Depth32Float)];

/// Picks the sRGB colour format among the runtime's (refuses a list without one).
pub fn pick_color_format(offered: &[u32]) -> Result<(vk::Format, wgpu::TextureFormat), XrError> {
    COLOR_FORMATS
        .into_iter()
        .find(|(vk, _)| offered.contains(&(vk.as_raw() as u32)))
        .ok_or_else(|| XrError::NoSrgbFormat(offered.to_vec()))
}

/// Picks a depth format the renderer uses, if the runtime offers one.
pub fn pick_depth_format(offered: &[u32]) -> Option<(vk::Format, wgpu::TextureFormat)> {
    DEPTH_FORMATS
        .into_iter()
        .find(|(vk, _)| offered.contains(&(vk.as_raw() as u32)))
}

/// One swapchain with its images as wgpu textures (2 array layers: left, right).
pub struct EyeSwapchain {
    /// Its images (dropped before the swapchain that owns them).
    pub textures: Vec<wgpu::Texture>,
    /// The OpenXR swapchain.
    pub swapchain: xr::Swapchain<xr::Vulkan>,
    /// wgpu format.
    pub format: wgpu::TextureFormat,
    /// Per-eye size, pixels.
    pub size: (u32, u32),
}

impl EyeSwapchain {
    /// Creates a 2-layer swapchain of `format` and wraps its images.
    pub fn new(
        session: &xr::Session<xr::Vulkan>,
        device: &wgpu::Device,
        format: (vk::Format, wgpu::TextureFormat),
        size: (u32, u32),
        depth: bool,
    ) -> Result<EyeSwapchain, XrError> {
        let usage = if depth {
            xr::SwapchainUsageFlags::DEPTH_STENCIL_ATTACHMENT
        } else {
            // TRANSFER_SRC: the eye images can be read back (screenshots, tests).
            xr::SwapchainUsageFlags::COLOR_ATTACHMENT
                | xr::SwapchainUsageFlags::SAMPLED
                | xr::SwapchainUsageFlags::TRANSFER_SRC
        };
        let swapchain = session
            .create_swapchain(&xr::SwapchainCreateInfo {
                create_flags: xr::SwapchainCreateFlags::EMPTY,
                usage_flags: usage,
                format: format.0.as_raw() as u32,
                sample_count: 1,
                width: size.0,
                height: size.1,
                face_count: 1,
                array_size: 2,
                mip_count: 1,
            })
            .call("xrCreateSwapchain")?;
        let images = swapchain
            .enumerate_images()
            .call("xrEnumerateSwapchainImages")?;
        let (hal_uses, wgpu_usage) = if depth {
            (
                wgpu::TextureUses::DEPTH_STENCIL_WRITE | wgpu::TextureUses::DEPTH_STENCIL_READ,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
        } else {
            (
                wgpu::TextureUses::COLOR_TARGET
                    | wgpu::TextureUses::COPY_SRC
                    | wgpu::TextureUses::RESOURCE,
                wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_SRC
                    | wgpu::TextureUsages::TEXTURE_BINDING,
            )
        };
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 2,
        };
        let mut textures = Vec::with_capacity(images.len());
        for image in images {
            // SAFETY: the VkImage belongs to the runtime's swapchain on this device, created
            // with the usage above; wgpu does not own its memory (External).
            let hal_texture = unsafe {
                let Some(hal_device) = device.as_hal::<VkApi>() else {
                    return Err(XrError::Readback("the wgpu device is not Vulkan".into()));
                };
                hal_device.texture_from_raw(
                    vk::Image::from_raw(image),
                    &hal::TextureDescriptor {
                        label: Some("xr swapchain"),
                        size: extent,
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: format.1,
                        usage: hal_uses,
                        memory_flags: hal::MemoryFlags::empty(),
                        view_formats: vec![],
                    },
                    // A no-op drop callback: the runtime owns the VkImage (with `None`,
                    // wgpu-hal would destroy it, and the runtime would destroy it again).
                    Some(Box::new(|| {})),
                    hal::vulkan::TextureMemory::External,
                )
            };
            // SAFETY: the hal texture was created on this device above.
            let texture = unsafe {
                device.create_texture_from_hal::<VkApi>(
                    hal_texture,
                    &wgpu::TextureDescriptor {
                        label: Some("xr swapchain"),
                        size: extent,
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: format.1,
                        usage: wgpu_usage,
                        view_formats: &[],
                    },
                    wgpu::TextureUses::UNINITIALIZED,
                )
            };
            textures.push(texture);
        }
        Ok(EyeSwapchain {
            swapchain,
            textures,
            format: format.1,
            size,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_is_required_and_preferred() {
        let rgba = vk::Format::R8G8B8A8_SRGB.as_raw() as u32;
        let bgra = vk::Format::B8G8R8A8_SRGB.as_raw() as u32;
        let unorm = vk::Format::R8G8B8A8_UNORM.as_raw() as u32;
        assert_eq!(
            pick_color_format(&[unorm, bgra, rgba]).unwrap().1,
            wgpu::TextureFormat::Rgba8UnormSrgb
        );
        assert_eq!(
            pick_color_format(&[bgra]).unwrap().1,
            wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let e = pick_color_format(&[unorm]).unwrap_err();
        assert!(e.to_string().contains("no sRGB swapchain format"), "{e}");
        assert!(pick_depth_format(&[unorm]).is_none());
    }
}
