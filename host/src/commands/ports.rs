//! `elastica ports`: the serial ports with what is known of them. A USB
//! port that names itself as the scale (its product string, or the VID/PID
//! of `elastica_proto::usb`) is asked who it is (an Identify and a Build
//! request), so that the list says which port is which instrument.

use crate::error::CliError;
use crate::link::Link;
use crate::output::Report;
use elastica_proto::Message;
use std::time::Duration;

/// How long `ports` waits for a scale's answer.
const ASK_TIMEOUT: Duration = Duration::from_millis(300);

/// Whether a USB serial port is the scale's: the product string it
/// announces, or its VID/PID.
pub fn is_scale(u: &serialport::UsbPortInfo) -> bool {
    use elastica_proto::usb;
    u.product.as_deref() == Some(usb::PRODUCT) || (u.vid, u.pid) == (usb::VID, usb::PID)
}

/// What the instrument on `path` says it is: firmware, device id and its
/// build's board, or `None` when nothing answers as the scale.
pub fn identify(path: &str) -> Option<String> {
    let mut link = Link::open(path).ok()?;
    let Ok(Message::IdentifyReply {
        firmware,
        device_id,
        ..
    }) = link.request(Message::Identify, ASK_TIMEOUT)
    else {
        return None;
    };
    let mut text = format!(
        "elastica arm scale, firmware {}.{}.{}, device {device_id:016x}",
        firmware[0], firmware[1], firmware[2]
    );
    if let Ok(Message::BuildReply(b)) = link.request(Message::Build, ASK_TIMEOUT) {
        let board = String::from_utf8_lossy(&b.board);
        let board = board.trim_end_matches('\0');
        if !board.is_empty() {
            text.push_str(&format!(", board {board}"));
        }
    }
    Some(text)
}

/// `elastica ports`.
pub fn ports() -> Result<Report, CliError> {
    let list = serialport::available_ports().unwrap_or_default();
    let virtual_ones = crate::device::registry::running();
    if list.is_empty() && virtual_ones.is_empty() {
        println!("no serial ports found (a virtual instrument: elastica sim-device)");
    }
    for (pty, scenario, pid) in virtual_ones {
        println!(
            "{pty:24} virtual instrument (elastica sim-device, scenario {scenario}, pid {pid})"
        );
    }
    for p in list {
        let what = match p.port_type {
            serialport::SerialPortType::UsbPort(u) => {
                let usb = format!(
                    "USB {:04x}:{:04x} {}",
                    u.vid,
                    u.pid,
                    u.product.clone().unwrap_or_default()
                );
                if is_scale(&u) {
                    match identify(&p.port_name) {
                        Some(who) => format!("{usb}: {who}"),
                        None => format!("{usb}: the scale's USB port, not answering"),
                    }
                } else {
                    usb
                }
            }
            serialport::SerialPortType::PciPort => "PCI".into(),
            serialport::SerialPortType::BluetoothPort => "Bluetooth".into(),
            serialport::SerialPortType::Unknown => "unknown".into(),
        };
        println!("{:24} {what}", p.port_name);
    }
    Ok(Report::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn usb(vid: u16, pid: u16, product: Option<&str>) -> serialport::UsbPortInfo {
        serialport::UsbPortInfo {
            vid,
            pid,
            serial_number: None,
            manufacturer: None,
            product: product.map(str::to_string),
        }
    }

    #[test]
    fn the_scale_is_known_by_its_product_string_or_its_ids() {
        assert!(is_scale(&usb(0x0483, 0x5740, Some("elastica arm scale"))));
        assert!(is_scale(&usb(0x1209, 0x0001, None)));
        assert!(!is_scale(&usb(
            0x0483,
            0x5740,
            Some("STM32 Virtual ComPort")
        )));
        assert!(!is_scale(&usb(0x1a86, 0x7523, Some("USB Serial"))));
    }

    #[test]
    fn nothing_at_a_path_is_no_scale() {
        assert_eq!(identify("/dev/nonexistent-elastica"), None);
    }
}
