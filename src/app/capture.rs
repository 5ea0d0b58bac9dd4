//! Frame captures with RenderDoc's in-application API, when the game was launched under
//! RenderDoc (`renderdoccmd capture yamidama ...`, or the RenderDoc UI's "Launch"): `render
//! --capture-frame N` and F9 in `play` capture one whole frame, submission through present.
//!
//! We never load RenderDoc ourselves: loading its library into a process it did not launch
//! hooks the graphics API half-way and captures nothing useful. So the library is looked up
//! only among those already loaded (dlopen with RTLD_NOLOAD; GetModuleHandle on Windows).
//!
//! The function table is laid out as `RENDERDOC_API_1_1_2` in RenderDoc's `renderdoc_app.h`;
//! later API versions only append to it, so asking for 1.1.2 works with every RenderDoc since
//! 1.1 (RenderDoc may hand back a newer table: its prefix is the same).

use std::ffi::{c_char, c_int, c_void};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

/// The help's advice, for every "not attached" message.
pub const LAUNCH_HINT: &str = "launch yamidama under RenderDoc, e.g. `renderdoccmd capture yamidama render \
     --capture-frame 1` or `renderdoccmd capture yamidama play` (or the RenderDoc UI's Launch Application)";

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CaptureError {
    #[error("RenderDoc is not attached to this process: {LAUNCH_HINT}")]
    NotAttached,
    #[error("RenderDoc is attached but unusable: {0}")]
    Unusable(String),
}

/// `eRENDERDOC_API_Version_1_1_2`: the oldest table with everything used here.
const API_VERSION_1_1_2: c_int = 10102;

type Unused = Option<unsafe extern "C" fn()>;
type GetApi = unsafe extern "C" fn(version: c_int, out: *mut *mut c_void) -> c_int;

/// `RENDERDOC_API_1_1_2`, field for field in the header's order (unions are one pointer). Only
/// the entries called here are typed; the others are placeholders of the same size.
#[repr(C)]
struct ApiTable {
    get_api_version: Option<unsafe extern "C" fn(major: *mut c_int, minor: *mut c_int, patch: *mut c_int)>,
    _set_capture_option_u32: Unused,
    _set_capture_option_f32: Unused,
    _get_capture_option_u32: Unused,
    _get_capture_option_f32: Unused,
    _set_focus_toggle_keys: Unused,
    _set_capture_keys: Unused,
    _get_overlay_bits: Unused,
    _mask_overlay_bits: Unused,
    _remove_hooks: Unused,
    _unload_crash_handler: Unused,
    _set_capture_file_path_template: Unused,
    _get_capture_file_path_template: Unused,
    get_num_captures: Option<unsafe extern "C" fn() -> u32>,
    get_capture: Option<
        unsafe extern "C" fn(idx: u32, filename: *mut c_char, path_length: *mut u32, timestamp: *mut u64) -> u32,
    >,
    _trigger_capture: Unused,
    _is_target_control_connected: Unused,
    _launch_replay_ui: Unused,
    _set_active_window: Unused,
    start_frame_capture: Option<unsafe extern "C" fn(device: *mut c_void, window: *mut c_void)>,
    _is_frame_capturing: Unused,
    end_frame_capture: Option<unsafe extern "C" fn(device: *mut c_void, window: *mut c_void) -> u32>,
    _trigger_multi_frame_capture: Unused,
}

/// The entry points used, checked present when RenderDoc is found.
#[derive(Clone, Copy)]
struct Calls {
    get_num_captures: unsafe extern "C" fn() -> u32,
    get_capture: unsafe extern "C" fn(u32, *mut c_char, *mut u32, *mut u64) -> u32,
    start_frame_capture: unsafe extern "C" fn(*mut c_void, *mut c_void),
    end_frame_capture: unsafe extern "C" fn(*mut c_void, *mut c_void) -> u32,
}

/// RenderDoc's API in this process.
pub struct RenderDoc {
    calls: Calls,
    /// The API version RenderDoc handed back (at least 1.1.2).
    pub version: (i32, i32, i32),
    /// Keeps our reference to the library (RenderDoc's own keeps it loaded anyway).
    _library: libloading::Library,
    /// A capture is in progress: RenderDoc's captures must not overlap.
    capturing: AtomicBool,
}

/// What was found, once found. "Not attached" is not kept: the lookup is cheap, and where
/// only RenderDoc's Vulkan layer is enabled the loader brings the library in with the instance.
static RENDERDOC: OnceLock<Result<RenderDoc, CaptureError>> = OnceLock::new();

/// RenderDoc's API if the process was launched under RenderDoc.
pub fn renderdoc() -> Result<&'static RenderDoc, CaptureError> {
    if let Some(found) = RENDERDOC.get() {
        return found.as_ref().map_err(Clone::clone);
    }
    match find() {
        Err(CaptureError::NotAttached) => Err(CaptureError::NotAttached),
        found => RENDERDOC.get_or_init(|| found).as_ref().map_err(Clone::clone),
    }
}

/// True when RenderDoc is attached (and usable).
pub fn attached() -> bool {
    renderdoc().is_ok()
}

fn find() -> Result<RenderDoc, CaptureError> {
    let library = loaded_library().ok_or(CaptureError::NotAttached)?;
    let unusable = |what: &str| CaptureError::Unusable(what.to_string());
    // SAFETY: RENDERDOC_GetAPI has this signature in every RenderDoc (renderdoc_app.h).
    let get_api: GetApi = *unsafe { library.get::<GetApi>(b"RENDERDOC_GetAPI\0") }
        .map_err(|e| CaptureError::Unusable(format!("it has no RENDERDOC_GetAPI ({e})")))?;
    let mut table: *mut c_void = std::ptr::null_mut();
    // SAFETY: `table` is a valid place for the pointer GetAPI writes; it writes nothing on failure.
    let ok = unsafe { get_api(API_VERSION_1_1_2, &mut table) };
    if ok != 1 || table.is_null() {
        return Err(unusable("it does not offer API 1.1.2 (RenderDoc 1.1 or later is needed)"));
    }
    // SAFETY: GetAPI succeeded, so `table` points at a RENDERDOC_API_1_1_2 (or a newer table with
    // the same prefix) that RenderDoc keeps for the life of the process.
    let t = unsafe { &*table.cast::<ApiTable>() };
    let mut version = (0, 0, 0);
    if let Some(f) = t.get_api_version {
        // SAFETY: three valid out-pointers, as the header asks.
        unsafe { f(&mut version.0, &mut version.1, &mut version.2) };
    }
    let calls = match (t.get_num_captures, t.get_capture, t.start_frame_capture, t.end_frame_capture) {
        (Some(get_num_captures), Some(get_capture), Some(start_frame_capture), Some(end_frame_capture)) => {
            Calls { get_num_captures, get_capture, start_frame_capture, end_frame_capture }
        }
        _ => return Err(unusable("its API table lacks the frame capture calls")),
    };
    Ok(RenderDoc { calls, version, _library: library, capturing: AtomicBool::new(false) })
}

/// RenderDoc's library if something (RenderDoc's launcher) already loaded it into us.
#[cfg(unix)]
fn loaded_library() -> Option<libloading::Library> {
    // SAFETY: RTLD_NOLOAD only returns a library already loaded (and initialised): no library
    // code runs because of this call.
    let lib =
        unsafe { libloading::os::unix::Library::open(Some("librenderdoc.so"), libc::RTLD_NOW | libc::RTLD_NOLOAD) };
    lib.ok().map(Into::into)
}

#[cfg(windows)]
fn loaded_library() -> Option<libloading::Library> {
    libloading::os::windows::Library::open_already_loaded("renderdoc.dll").ok().map(Into::into)
}

#[cfg(not(any(unix, windows)))]
fn loaded_library() -> Option<libloading::Library> {
    None
}

impl RenderDoc {
    /// Starts capturing every API call until the returned capture ends: put it around one
    /// whole frame, from before its command buffers are begun to after its present.
    pub fn start_frame(&'static self) -> Result<FrameCapture, CaptureError> {
        if self.capturing.swap(true, Ordering::AcqRel) {
            return Err(CaptureError::Unusable("a capture is already in progress".into()));
        }
        // SAFETY: NULL device and window are RenderDoc's wildcard: the one device (and window)
        // this process has; overlapping captures are excluded above.
        unsafe { (self.calls.start_frame_capture)(std::ptr::null_mut(), std::ptr::null_mut()) };
        Ok(FrameCapture { renderdoc: self, ended: false })
    }

    /// How many captures RenderDoc has written for this process.
    pub fn capture_count(&self) -> u32 {
        // SAFETY: no arguments; callable any time.
        unsafe { (self.calls.get_num_captures)() }
    }

    /// The file of capture `index` (0-based, oldest first).
    pub fn capture_path(&self, index: u32) -> Option<PathBuf> {
        let mut len = 0u32;
        // SAFETY: NULL filename and timestamp are allowed: only the length is written.
        let ok = unsafe { (self.calls.get_capture)(index, std::ptr::null_mut(), &mut len, std::ptr::null_mut()) };
        if ok != 1 || len == 0 {
            return None;
        }
        // The length counts the terminating NUL; one byte spare in case a version does not.
        let mut buf = vec![0u8; len as usize + 1];
        // SAFETY: `buf` holds `len` bytes and the NUL, which is what RenderDoc writes.
        let ok = unsafe { (self.calls.get_capture)(index, buf.as_mut_ptr().cast(), &mut len, std::ptr::null_mut()) };
        if ok != 1 {
            return None;
        }
        let end = buf.iter().position(|b| *b == 0).unwrap_or(buf.len());
        Some(PathBuf::from(String::from_utf8_lossy(&buf[..end]).into_owned()))
    }
}

/// A capture in progress; `end` (or dropping it) ends it.
pub struct FrameCapture {
    renderdoc: &'static RenderDoc,
    ended: bool,
}

impl FrameCapture {
    /// Ends the capture and returns the file RenderDoc wrote (None if it wrote none).
    pub fn end(mut self) -> Result<Option<PathBuf>, CaptureError> {
        self.finish()
    }

    fn finish(&mut self) -> Result<Option<PathBuf>, CaptureError> {
        if self.ended {
            return Ok(None);
        }
        self.ended = true;
        let rd = self.renderdoc;
        let before = rd.capture_count();
        // SAFETY: the wildcard device and window, as `start_frame` began with.
        let ok = unsafe { (rd.calls.end_frame_capture)(std::ptr::null_mut(), std::ptr::null_mut()) };
        rd.capturing.store(false, Ordering::Release);
        if ok != 1 {
            return Err(CaptureError::Unusable("RenderDoc reported the capture failed".into()));
        }
        let after = rd.capture_count();
        Ok(if after > before { rd.capture_path(after - 1) } else { None })
    }
}

impl Drop for FrameCapture {
    fn drop(&mut self) {
        if !self.ended {
            report(self.finish());
        }
    }
}

/// Prints where a capture went (the window's captures, which nobody waits on).
fn report(result: Result<Option<PathBuf>, CaptureError>) {
    match result {
        Ok(Some(path)) => eprintln!("RenderDoc captured the frame: {}", path.display()),
        Ok(None) => eprintln!("RenderDoc ended the capture but reported no file"),
        Err(e) => eprintln!("frame capture: {e}"),
    }
}

/// F9 in the window asked for a capture of the next presented frame.
static NEXT_FRAME: AtomicBool = AtomicBool::new(false);
static TOLD_NOT_ATTACHED: AtomicBool = AtomicBool::new(false);

/// The capture key in `play` (winit's name). F12 and Print Screen are RenderDoc's own capture
/// keys and F3 is the game's debug overlay; F9 is bound to nothing.
pub const CAPTURE_KEY: &str = "F9";

/// The capture key was pressed: the next presented frame is captured; without RenderDoc, says
/// so (once per process).
pub fn request_next_frame() {
    match renderdoc() {
        Ok(_) => {
            NEXT_FRAME.store(true, Ordering::Release);
            eprintln!("RenderDoc: capturing the next frame");
        }
        Err(e) => {
            if !TOLD_NOT_ATTACHED.swap(true, Ordering::AcqRel) {
                eprintln!("{CAPTURE_KEY}: {e}");
            }
        }
    }
}

/// Called right before the window renders and presents a frame: the capture `request_next_frame`
/// asked for, which ends (and prints its file) when dropped after the present.
pub fn next_frame_if_requested() -> Option<FrameCapture> {
    if !NEXT_FRAME.swap(false, Ordering::AcqRel) {
        return None;
    }
    match renderdoc().and_then(RenderDoc::start_frame) {
        Ok(capture) => Some(capture),
        Err(e) => {
            eprintln!("frame capture: {e}");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_matches_renderdoc_app_h() {
        let p = std::mem::size_of::<usize>();
        // RENDERDOC_API_1_1_2: 23 pointers; StartFrameCapture is the 20th, EndFrameCapture the 22nd.
        assert_eq!(std::mem::size_of::<ApiTable>(), 23 * p);
        assert_eq!(std::mem::offset_of!(ApiTable, get_num_captures), 13 * p);
        assert_eq!(std::mem::offset_of!(ApiTable, get_capture), 14 * p);
        assert_eq!(std::mem::offset_of!(ApiTable, start_frame_capture), 19 * p);
        assert_eq!(std::mem::offset_of!(ApiTable, end_frame_capture), 21 * p);
    }

    #[test]
    fn a_normal_process_has_no_renderdoc() {
        // The test binary was not launched under RenderDoc (the CI never is).
        assert_eq!(renderdoc().err(), Some(CaptureError::NotAttached));
        assert!(!attached());
        assert!(next_frame_if_requested().is_none());
        request_next_frame();
        assert!(next_frame_if_requested().is_none(), "no capture is armed without RenderDoc");
    }
}
