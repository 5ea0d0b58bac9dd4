#![no_main]
// libFuzzer calls this with each input; the body is the library's, shared with the tests.
libfuzzer_sys::fuzz_target!(|data: &[u8]| yamidama::fuzz_targets::settings_file(data));
