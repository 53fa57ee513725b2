//! Adapter choice and device set-up (Vulkan only, no surface).

use super::RenderError;
use std::fmt;
use std::str::FromStr;

/// Which Vulkan adapter renders.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum AdapterChoice {
    /// A real GPU when there is one, else the CPU renderer.
    Auto,
    /// The CPU renderer (lavapipe/llvmpipe): the same pixels on every machine. The default.
    #[default]
    Cpu,
    /// A discrete, integrated or virtual GPU; an error when there is none.
    Gpu,
    /// The first adapter whose name contains this text (case-insensitive).
    Name(String),
}

impl FromStr for AdapterChoice {
    type Err = std::convert::Infallible;

    /// `auto`, `cpu`, `gpu`, or any other text as a name substring.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "auto" => AdapterChoice::Auto,
            "cpu" => AdapterChoice::Cpu,
            "gpu" => AdapterChoice::Gpu,
            _ => AdapterChoice::Name(s.trim().to_string()),
        })
    }
}

impl fmt::Display for AdapterChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AdapterChoice::Auto => f.write_str("auto"),
            AdapterChoice::Cpu => f.write_str("cpu"),
            AdapterChoice::Gpu => f.write_str("gpu"),
            AdapterChoice::Name(n) => write!(f, "{n:?}"),
        }
    }
}

/// An open device and its queue.
pub(super) struct Gpu {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

fn is_gpu(t: wgpu::DeviceType) -> bool {
    matches!(
        t,
        wgpu::DeviceType::DiscreteGpu
            | wgpu::DeviceType::IntegratedGpu
            | wgpu::DeviceType::VirtualGpu
    )
}

/// Index of the adapter `choice` picks among `(name, type)` pairs; discrete GPUs rank first.
/// The message of [`RenderError::NoAdapter`]: with no adapter at all, how to install the CPU
/// renderer; with adapters that do not match, what there is and which choice would work.
pub(crate) fn no_adapter_message(wanted: &str, found: &str) -> String {
    if found == "none" {
        return format!(
            "no Vulkan adapter matches {wanted} (found: none); install Mesa's Vulkan drivers for \
             the CPU renderer lavapipe (Debian/Ubuntu: `apt install mesa-vulkan-drivers`) and \
             check with `vulkaninfo --summary`"
        );
    }
    let hint = if wanted == "gpu" {
        "`gpu` needs a hardware GPU with a Vulkan driver; choose `cpu` (lavapipe, the same \
         pixels everywhere) or `auto` (a GPU when there is one)"
            .to_string()
    } else {
        "pick one of them by a part of its name, or `cpu` / `auto`".to_string()
    };
    format!("no Vulkan adapter matches {wanted} (found: {found}); {hint}")
}

fn pick(choice: &AdapterChoice, adapters: &[(String, wgpu::DeviceType)]) -> Option<usize> {
    let rank = |t: wgpu::DeviceType| match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        _ => 3,
    };
    let first_gpu = || {
        (0..adapters.len())
            .filter(|&i| is_gpu(adapters[i].1))
            .min_by_key(|&i| rank(adapters[i].1))
    };
    let first_cpu = || adapters.iter().position(|a| a.1 == wgpu::DeviceType::Cpu);
    match choice {
        AdapterChoice::Cpu => first_cpu(),
        AdapterChoice::Gpu => first_gpu(),
        AdapterChoice::Auto => first_gpu().or_else(first_cpu),
        AdapterChoice::Name(n) => {
            let n = n.to_lowercase();
            adapters
                .iter()
                .position(|a| a.0.to_lowercase().contains(&n))
        }
    }
}

impl Gpu {
    pub fn open(choice: &AdapterChoice) -> Result<Self, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::VULKAN,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::VULKAN));
        let infos: Vec<(String, wgpu::DeviceType)> = adapters
            .iter()
            .map(|a| {
                let i = a.get_info();
                (i.name, i.device_type)
            })
            .collect();
        let Some(index) = pick(choice, &infos) else {
            let found = if infos.is_empty() {
                "none".to_string()
            } else {
                infos
                    .iter()
                    .map(|(n, t)| format!("{n} ({t:?})"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Err(RenderError::NoAdapter {
                wanted: choice.to_string(),
                found,
            });
        };
        let adapter = adapters.into_iter().nth(index).expect("index from pick");
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("facevo render"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device {
            adapter: infos[index].0.clone(),
            reason: e.to_string(),
        })?;
        Ok(Gpu {
            adapter,
            device,
            queue,
        })
    }

    pub fn description(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} / {} {}", i.name, i.driver, i.driver_info)
            .trim()
            .to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::DeviceType::*;

    #[test]
    fn choices_pick_the_expected_adapter() {
        let list = vec![
            ("llvmpipe (LLVM 15)".to_string(), Cpu),
            ("Intel UHD".to_string(), IntegratedGpu),
            ("NVIDIA H100".to_string(), DiscreteGpu),
        ];
        assert_eq!(pick(&AdapterChoice::Cpu, &list), Some(0));
        assert_eq!(pick(&AdapterChoice::Gpu, &list), Some(2));
        assert_eq!(pick(&AdapterChoice::Auto, &list), Some(2));
        assert_eq!(pick(&"intel".parse().unwrap(), &list), Some(1));
        assert_eq!(pick(&"amd".parse().unwrap(), &list), None);
        assert_eq!(pick(&AdapterChoice::Auto, &list[..1]), Some(0));
        assert_eq!(pick(&AdapterChoice::Gpu, &list[..1]), None);
    }

    #[test]
    fn a_gpu_request_on_a_cpu_only_machine_does_not_ask_to_install_lavapipe() {
        let e = RenderError::NoAdapter {
            wanted: AdapterChoice::Gpu.to_string(),
            found: "llvmpipe (LLVM 15.0.6, 256 bits) (Cpu)".into(),
        }
        .to_string();
        assert!(!e.contains("install"), "{e}");
        assert!(e.contains("`cpu`") && e.contains("llvmpipe"), "{e}");
        assert!(
            !e.contains("--"),
            "the library names no command-line flag: {e}"
        );
    }

    #[test]
    fn missing_adapter_error_names_the_package_and_the_check() {
        let e = RenderError::NoAdapter {
            wanted: AdapterChoice::Cpu.to_string(),
            found: "none".into(),
        }
        .to_string();
        assert!(
            e.contains("mesa-vulkan-drivers") && e.contains("vulkaninfo --summary"),
            "{e}"
        );
    }
}
