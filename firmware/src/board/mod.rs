//! Rules a board's main loop follows that are the firmware's to decide,
//! sans IO so that the desktop tests them: when a USB port counts as open
//! ([`usb_open`]) and when the watchdog may be fed ([`watchdog`]).

pub mod usb_open;
pub mod watchdog;
