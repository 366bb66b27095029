//! Unit tests of the boundary: panics and refusals become a status and a per-thread message.

use super::*;

fn last_error() -> String {
    // SAFETY: never null, NUL-terminated, read before the next call on this thread.
    unsafe { CStr::from_ptr(aniso_last_error()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn a_panic_becomes_a_status_and_a_message() {
    let status = guard(|| panic!("boom at the boundary"));
    assert_eq!(status, ANISO_ERR_PANIC);
    assert!(
        last_error().contains("boom at the boundary"),
        "{}",
        last_error()
    );
    let status = guard(|| std::panic::panic_any(7_u8));
    assert_eq!(status, ANISO_ERR_PANIC);
    assert!(last_error().contains("without a message"));
    // A successful call leaves the message as it was.
    assert_eq!(guard(|| Ok(())), ANISO_OK);
    assert!(last_error().contains("without a message"));
}

#[test]
fn messages_are_per_thread() {
    assert_eq!(guard(|| Err(Failure::null("here"))), ANISO_ERR_NULL);
    std::thread::spawn(|| {
        assert_eq!(last_error(), "");
        guard(|| Err(Failure::null("there")));
        assert_eq!(last_error(), "there: null pointer");
    })
    .join()
    .unwrap();
    assert_eq!(last_error(), "here: null pointer");
}
