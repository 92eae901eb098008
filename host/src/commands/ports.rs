//! `elastica ports`: the serial ports with what is known of them.

use crate::error::CliError;
use crate::output::Report;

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
            serialport::SerialPortType::UsbPort(u) => format!(
                "USB {:04x}:{:04x} {}",
                u.vid,
                u.pid,
                u.product.unwrap_or_default()
            ),
            serialport::SerialPortType::PciPort => "PCI".into(),
            serialport::SerialPortType::BluetoothPort => "Bluetooth".into(),
            serialport::SerialPortType::Unknown => "unknown".into(),
        };
        println!("{:24} {what}", p.port_name);
    }
    Ok(Report::default())
}
