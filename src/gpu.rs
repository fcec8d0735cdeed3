//! The wgpu device that the induced-velocity engine (`crate::induced`) and the frame renderer
//! (`crate::render`) both open: the adapter choice, opening a device, waiting for a readback,
//! and the errors a device can give.

use std::time::Duration;

/// What a GPU device can refuse or lose.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DeviceError {
    /// No adapter of the requested kind.
    #[error("no suitable GPU adapter: {0}")]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the GPU refused a device: {0}")]
    RequestDevice(String),
    /// The device ran out of memory.
    #[error("the GPU is out of memory: {0}")]
    OutOfMemory(String),
    /// wgpu rejected a shader, pipeline or command (a bug in flapsim).
    #[error("GPU validation error: {0}")]
    Validation(String),
    /// The device was lost or stopped answering.
    #[error("the GPU device was lost: {0}")]
    DeviceLost(String),
}

/// Which adapter to ask wgpu for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdapterChoice {
    /// A hardware GPU (discrete or integrated); an error if there is none.
    Hardware,
    /// The software fallback adapter (lavapipe on Linux).
    Software,
}

/// Opens an adapter of the chosen kind (a hardware one refuses a CPU adapter, a software one
/// anything else) and a device on it with the adapter's limits. Shared by the induced-velocity
/// engine and the frame renderer. An adapter kind found absent stays absent for the process
/// (the `ABSENT_ADAPTERS` cache): it is not asked for again.
pub fn open_device(
    choice: AdapterChoice,
    label: &str,
) -> Result<(wgpu::Device, wgpu::Queue, wgpu::AdapterInfo), DeviceError> {
    if let Some(absent) = absent_adapter(choice) {
        return Err(absent);
    }
    let opened = open_device_uncached(choice, label);
    if let Err(e @ DeviceError::NoAdapter(_)) = &opened {
        remember_absent_adapter(choice, e.clone());
    }
    opened
}

/// The adapter kinds this process found absent, with the error they gave. An adapter does not
/// appear while a process runs, and asking again costs a new wgpu instance, the Vulkan loader's
/// enumeration of its drivers and their loading (on a machine without a GPU, about a fifth of
/// a diagnosis of a small vortex scene went there, one probe per model run, before this cache).
static ABSENT_ADAPTERS: std::sync::Mutex<Vec<(AdapterChoice, DeviceError)>> =
    std::sync::Mutex::new(Vec::new());

fn absent_adapter(choice: AdapterChoice) -> Option<DeviceError> {
    let absent = ABSENT_ADAPTERS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    absent
        .iter()
        .find(|(c, _)| *c == choice)
        .map(|(_, e)| e.clone())
}

fn remember_absent_adapter(choice: AdapterChoice, error: DeviceError) {
    let mut absent = ABSENT_ADAPTERS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if !absent.iter().any(|(c, _)| *c == choice) {
        absent.push((choice, error));
    }
}

fn open_device_uncached(
    choice: AdapterChoice,
    label: &str,
) -> Result<(wgpu::Device, wgpu::Queue, wgpu::AdapterInfo), DeviceError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: choice == AdapterChoice::Software,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| DeviceError::NoAdapter(e.to_string()))?;
    let info = adapter.get_info();
    let is_cpu = info.device_type == wgpu::DeviceType::Cpu;
    match choice {
        AdapterChoice::Hardware if is_cpu => {
            return Err(DeviceError::NoAdapter(format!(
                "only a software adapter is present ({})",
                info.name
            )));
        }
        AdapterChoice::Software if !is_cpu => {
            return Err(DeviceError::NoAdapter(format!(
                "no software adapter; wgpu offered {} ({:?})",
                info.name, info.device_type
            )));
        }
        _ => {}
    }
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some(label),
        required_features: wgpu::Features::empty(),
        required_limits: adapter.limits(),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }))
    .map_err(|e| DeviceError::RequestDevice(e.to_string()))?;
    Ok((device, queue, info))
}

/// Maps a readback buffer slice and waits (up to ten minutes of GPU work, then five seconds for
/// the callback) until it can be read; a failure is a lost device.
pub fn map_for_reading(
    device: &wgpu::Device,
    slice: &wgpu::BufferSlice,
) -> Result<(), DeviceError> {
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: Some(Duration::from_secs(600)),
        })
        .map_err(|e| DeviceError::DeviceLost(e.to_string()))?;
    match rx.recv_timeout(Duration::from_secs(5)) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(DeviceError::DeviceLost(e.to_string())),
        Err(_) => Err(DeviceError::DeviceLost(
            "the readback never completed".into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An adapter kind found absent is remembered with its error, and the next request gives
    /// that error without asking wgpu again (on a machine with a hardware GPU there is nothing
    /// to remember, and the test says so).
    #[test]
    fn an_absent_adapter_is_asked_for_once() {
        match open_device(AdapterChoice::Hardware, "test") {
            Ok((_, _, info)) => {
                eprintln!(
                    "a hardware adapter is present ({}): nothing to remember",
                    info.name
                );
                assert!(absent_adapter(AdapterChoice::Hardware).is_none());
            }
            Err(first @ DeviceError::NoAdapter(_)) => {
                assert_eq!(absent_adapter(AdapterChoice::Hardware), Some(first.clone()));
                let again = open_device(AdapterChoice::Hardware, "test").err();
                assert_eq!(again, Some(first));
            }
            Err(other) => eprintln!("the adapter is there but refused a device: {other}"),
        }
    }
}
