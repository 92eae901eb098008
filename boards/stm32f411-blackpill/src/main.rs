//! The elastica scale firmware on an STM32F411CEU6 "Black Pill": the
//! unchanged application with the real sensors. Board code only: clocks,
//! pins and peripherals wired to `elastica_firmware::app::App`; no
//! measurement logic. Pinout and flashing: README.md in this folder.
//!
//! * Angles: two AS5048A on SPI1 (PA5 SCK, PA6 MISO, PA7 MOSI; chip
//!   selects PB0 for psi0, PB1 for psie), SPI mode 1 at 750 kHz (1 MHz
//!   asked, 96 MHz / 128), one read of each per millisecond; each one's
//!   diagnostics (the magnet) every 100 ms, its samples invalid while the
//!   magnet is bad.
//! * Sliding length: the quadrature encoder on TIM2 in encoder mode (PA15
//!   channel 1, PB3 channel 2), a 32-bit hardware counter: no edge is
//!   missed at any speed the rod can move. (The hardware counts x4 and has
//!   no invalid-transition flag: `quad_invalid` stays 0.)
//! * Host link: USART1 (PA9 TX, PA10 RX), 8N1 at the `baud` configuration
//!   key (115,200 by default; MT-SICS clients often want 9600), received by
//!   interrupt into a 256-byte queue (nothing is lost while a table-build
//!   step holds the main loop), the protocol of PROTOCOL.md. PA10 (RX) is
//!   pulled up, so that an unwired RX does not float: noise on it would
//!   switch the replies to USART1 and feed the parser.
//! * Host link on USB: the USB-C connector (PA11 D-, PA12 D+, OTG FS) as a
//!   CDC-ACM serial port (`/dev/ttyACM0`, `COM3`), the same protocols as
//!   USART1 (which stays). The board answers on the link its last request
//!   came on, and streams there: one host at a time; the port counts as
//!   open while DTR is high or once a request came over it (Windows never
//!   raises DTR by itself: `firmware::board::usb_open`). USB needs the crystal
//!   (the PLL's 48 MHz within 0.25 %): on the HSI it stays off. VID/PID
//!   1209:0001 is a placeholder (`elastica_proto::usb`).
//! * End-stop switch at the weight's end (home stop): PB4 with its pull-up,
//!   the switch closing it to ground when the rod is against the stop. The
//!   factory configuration homes there (`homing` 1): TIM2 counts from 0
//!   at power-up, so there is no weight until the rod has been pushed
//!   against the stop (or `elastica home`).
//! * Index mark of the length encoder (Z, if it has one): PB10, TIM2's
//!   channels 3 and 4 capturing the count at the pulse's rising and falling
//!   edges, pulled up and filtered, used only with `quad_index` 1; the mark
//!   is the pulse's lower edge in both directions. Homed once at a stop, the
//!   instrument learns the mark's length and stores it (`index_a_m`);
//!   after later starts one pass over the mark homes it.
//! * Store: flash sectors 6 and 7, the firmware's append-only log (an
//!   erase only when a sector fills).
//! * Log: defmt over RTT (`probe-rs run` prints it).
//! * Watchdog: the IWDG, 8 s period, fed only while samples advance
//!   (`firmware::board::watchdog`: a loop that spins without sampling
//!   restarts the chip), stopped while a debugger halts the core. A
//!   128 KiB sector erase at x32 stalls the CPU for 1 s typically, 2 s at
//!   most (RM0383, DS10314): the spare sector is erased at start, before
//!   USB is connected, so that a compaction during weighing only programs.
//!   One erase in operation remains possible: the second compaction
//!   without a restart between (some 2,700 saves after the first), up to
//!   2 s without samples, USB polls or USART reception.
//! * Clock: 25 MHz crystal (the 16 MHz HSI if it does not start), 96 MHz
//!   core in voltage scale 1 (the F411 resets in scale 2, rated to
//!   84 MHz) with the PLL's 48 MHz ready for USB; SysTick counts
//!   milliseconds.
//! * Start: from the reset state whatever ran before. The ROM's DFU
//!   bootloader (`dfu-util -s 0x08000000:leave`) jumps to the image with
//!   its PLL running and VTOR in system memory; the image then restarts
//!   the chip once through the system reset request (and VTOR is set to
//!   its own table in any case, cortex-m-rt's `set-vtor`).
//! * Heartbeat: the LED on PC13 toggles every 500 ms; blinking fast, the
//!   board stopped on a fault the log names (an F411 with less than
//!   512 KiB of flash, a store that does not fit).
#![no_std]
#![no_main]

mod flash;

use core::cell::RefCell;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use defmt_rtt as _;
use elastica_core::invert::FrictionInverter;
use elastica_firmware::app::App;
use elastica_firmware::board::usb_open::UsbOpen;
use elastica_firmware::board::watchdog::FeedRule;
use elastica_firmware::drivers::as5048a::{As5048a, MagnetWatch};
use elastica_firmware::drivers::index::mark_count;
use elastica_firmware::pipeline::{AngleSample, Config, RawSample};
use elastica_firmware::storage::Store;
use elastica_firmware::tx_queue::TxQueue;
use embedded_hal::spi::SpiDevice;
use embedded_hal_bus::spi::RefCellDevice;
use embedded_hal_nb::serial::Read as _;
use embedded_hal_nb::serial::Write as _;
use flash::{BoardFlash, board_flash};
use static_cell::{ConstStaticCell, StaticCell};
use stm32f4xx_hal::gpio::PinState;
use stm32f4xx_hal::hal_02::Qei as _;
use stm32f4xx_hal::otg_fs::{USB, UsbBus, UsbBusType};
use stm32f4xx_hal::qei::Qei;
use stm32f4xx_hal::serial::config::Config as SerialConfig;
use stm32f4xx_hal::serial::{Rx, RxListen as _};
use stm32f4xx_hal::signature::Uid;
use stm32f4xx_hal::spi::{Mode, Phase, Polarity, Spi};
use stm32f4xx_hal::watchdog::IndependentWatchdog;
use stm32f4xx_hal::{interrupt, pac, prelude::*};
use usb_device::bus::UsbBusAllocator;
use usb_device::prelude::*;
use usbd_serial::SerialPort;

/// Bytes from the host, queued by the USART1 interrupt as they arrive (a
/// table-build step holds the main loop for about 0.26 ms, 3 bytes at
/// 115,200 baud, and the USART holds one).
static RX_BYTES: cortex_m::interrupt::Mutex<RefCell<heapless::Deque<u8, 256>>> =
    cortex_m::interrupt::Mutex::new(RefCell::new(heapless::Deque::new()));
/// The receiver, owned by the interrupt.
static RX: cortex_m::interrupt::Mutex<RefCell<Option<Rx<pac::USART1>>>> =
    cortex_m::interrupt::Mutex::new(RefCell::new(None));

#[interrupt]
fn USART1() {
    cortex_m::interrupt::free(|cs| {
        if let Some(rx) = RX.borrow(cs).borrow_mut().as_mut() {
            while let Ok(b) = rx.read() {
                // A full queue drops the byte: the host's next delimiter
                // resynchronises.
                let _ = RX_BYTES.borrow(cs).borrow_mut().push_back(b);
            }
        }
    });
}

/// The next byte the interrupt queued.
fn next_byte() -> Option<u8> {
    cortex_m::interrupt::free(|cs| RX_BYTES.borrow(cs).borrow_mut().pop_front())
}

/// The USB core's receive buffers (words): its two OUT endpoints, control
/// and CDC data, 64 bytes each, with room to spare.
static USB_MEMORY: ConstStaticCell<[u32; 40]> = ConstStaticCell::new([0; 40]);
/// The USB bus, which the device and the serial port borrow for good.
static USB_BUS: StaticCell<UsbBusAllocator<UsbBusType>> = StaticCell::new();
/// The USB serial number: the device id in hex.
static USB_SERIAL: ConstStaticCell<[u8; 16]> = ConstStaticCell::new([b'0'; 16]);

/// The USB serial port with 64-byte buffers (a full-speed bulk packet).
type UsbSerial = SerialPort<'static, UsbBusType, [u8; 64], [u8; 64]>;

/// Which line the host spoke on last: the replies and the stream go there.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Line {
    Usart,
    Usb,
}

/// Sensor sampling period (ms): 1 kHz.
const SAMPLE_PERIOD_MS: u32 = 1;
/// The store: sector 6 (offset from 0x08000000) and sector 7, one slot each.
const STORE_BASE: u32 = 0x0004_0000;
const STORE_SLOT: u32 = 0x0002_0000;
/// Watchdog period (ms).
const WATCHDOG_MS: u32 = 8_000;

static MILLIS: AtomicU32 = AtomicU32::new(0);
/// Storage of the pipeline's per-scale tables, all zero bytes: the static
/// is in .bss, zeroed at start, rather than in .data, whose 16 KiB of
/// initial values would take flash.
static TABLES: ConstStaticCell<FrictionInverter> =
    // SAFETY: all zero bytes are a valid FrictionInverter (floats,
    // integers, bools, and enums whose zero is a variant): const evaluation
    // checks the value of a static and refuses an invalid one. What it
    // holds does not matter besides: the pipeline builds the tables in it
    // before it reads them (`Pipeline::with_tables`).
    ConstStaticCell::new(unsafe { core::mem::MaybeUninit::zeroed().assume_init() });

#[exception]
fn SysTick() {
    MILLIS.fetch_add(1, Ordering::Relaxed);
}

/// One angle encoder's sample: the code, or invalid when the read failed
/// (bus error, parity, the device's error flag).
fn sample<S: SpiDevice>(enc: &mut As5048a<S>, last: &mut u16) -> AngleSample {
    match enc.angle() {
        Ok(code) => {
            *last = code;
            AngleSample { code, valid: true }
        }
        Err(_) => AngleSample {
            code: *last,
            valid: false,
        },
    }
}

/// A 64-bit device id from the chip's 96-bit unique id (FNV-1a).
fn device_id() -> u64 {
    let uid = Uid::get();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let bytes = uid
        .x()
        .to_le_bytes()
        .into_iter()
        .chain(uid.y().to_le_bytes())
        .chain([uid.waf_num()]);
    for b in bytes.chain(uid.lot_num().bytes()) {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Whether the clocks are not as a reset leaves them: the system clock
/// not the HSI, or the PLL or the crystal on (RM0383 6.3.1, 6.3.3). Then
/// something ran before this image without a reset (the ROM's DFU
/// bootloader, a debugger's jump).
fn clocks_not_at_reset(rcc: &pac::RCC) -> bool {
    let cr = rcc.cr().read();
    rcc.cfgr().read().sws().bits() != 0 || cr.pllon().bit_is_set() || cr.hseon().bit_is_set()
}

/// A busy-wait delay at the core clock, for the encoders' chip-select
/// hold (SysTick counts the milliseconds).
struct CycleDelay {
    hz: u32,
}

impl embedded_hal::delay::DelayNs for CycleDelay {
    fn delay_ns(&mut self, ns: u32) {
        let cycles = (u64::from(ns) * u64::from(self.hz)).div_ceil(1_000_000_000);
        cortex_m::asm::delay(cycles.max(1) as u32);
    }
}

#[entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        halt()
    };
    // Started by a jump, not a reset: restart from the reset state (the
    // next start finds the clocks at their reset values).
    if clocks_not_at_reset(&dp.RCC) {
        cortex_m::peripheral::SCB::sys_reset();
    }
    let mut watchdog = IndependentWatchdog::new(dp.IWDG);
    // A debugger halting the core stops the watchdog too: a breakpoint
    // does not reset the board.
    watchdog.stop_on_debug(&dp.DBGMCU, true);
    watchdog.start(WATCHDOG_MS.millis());

    // 96 MHz from the 25 MHz crystal (or the 16 MHz HSI when it does not
    // start: the HAL would wait for it forever), with the PLL's 48 MHz
    // ready for USB.
    let hse = hse_starts(&dp.RCC);
    // Voltage scale 1 before the clocks go to 96 MHz (scale 2, the reset
    // value, is rated to 84 MHz): the PWR clock on, VOS = 0b11.
    dp.RCC.apb1enr().modify(|_, w| w.pwren().set_bit());
    dp.PWR.cr().modify(|_, w| unsafe { w.vos().bits(0b11) });
    let rcc = dp.RCC.constrain();
    let cfgr = if hse {
        rcc.cfgr.use_hse(25.MHz())
    } else {
        rcc.cfgr
    };
    let clocks = cfgr.sysclk(96.MHz()).require_pll48clk().freeze();
    if !hse {
        defmt::warn!("no 25 MHz crystal: running on the internal oscillator (1 % clock)");
    }
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(clocks.hclk().raw() / 1000 - 1);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();
    cp.SYST.enable_interrupt();

    let gpioa = dp.GPIOA.split();
    let gpiob = dp.GPIOB.split();
    // The heartbeat: the blue LED on PC13 (active low), toggled every
    // 500 ms while the loop runs; blinking fast, the board stopped on a
    // fault it names in the log.
    let mut led = dp
        .GPIOC
        .split()
        .pc13
        .into_push_pull_output_in_state(PinState::High);
    // This image and its store need the F411CE's 512 KiB (a 256 KiB
    // F411CC has no sectors 6 and 7).
    let kib = flash_kib();
    if kib < 512 {
        defmt::error!(
            "{=u16} KiB of flash: this image needs an STM32F411CE (512 KiB)",
            kib
        );
        fail(&mut led, &mut watchdog);
    }

    let mode = Mode {
        polarity: Polarity::IdleLow,
        phase: Phase::CaptureOnSecondTransition,
    };
    let spi = Spi::new(
        dp.SPI1,
        (gpioa.pa5, gpioa.pa6, gpioa.pa7),
        mode,
        1.MHz(),
        &clocks,
    );
    let bus = RefCell::new(spi);
    let cs_psi0 = gpiob.pb0.into_push_pull_output_in_state(PinState::High);
    let cs_psie = gpiob.pb1.into_push_pull_output_in_state(PinState::High);
    // Chip select pins cannot fail to switch (the error type is Infallible).
    let hz = clocks.sysclk().raw();
    let Ok(d0) = RefCellDevice::new(&bus, cs_psi0, CycleDelay { hz });
    let Ok(de) = RefCellDevice::new(&bus, cs_psie, CycleDelay { hz });
    let (mut enc_psi0, mut enc_psie) = (As5048a::new(d0), As5048a::new(de));

    // PA15 and PB3 leave reset as JTAG pins (SWD needs only PA13/PA14):
    // inputs with pull-ups first, for open-collector encoder outputs.
    let qei = Qei::new(
        dp.TIM2,
        (
            gpioa.pa15.into_pull_up_input(),
            gpiob.pb3.into_pull_up_input(),
        ),
    );
    // The end-stop switch: closed (low) with the rod against the stop.
    let home_switch = gpiob.pb4.into_pull_up_input();
    // The encoder's index mark (Z) on PB10, TIM2's channel 3 in input
    // capture: the hardware latches the count at the mark's rising edge,
    // at any speed. Pulled up, so that an unwired Z does not float (the
    // firmware ignores it anyway unless `quad_index` is 1).
    let _index = gpiob.pb10.into_alternate::<1>().internal_pull_up(true);
    // SAFETY: `qei` owns TIM2 and has set its channels 1 and 2 as the
    // encoder's inputs; their filters, and channel 3's capture registers,
    // are touched here and (the capture) in the loop alone.
    let tim2 = unsafe { &*pac::TIM2::ptr() };
    // Input filters: an edge counts once the input has held for 8 timer
    // clocks (83 ns at 96 MHz: glitches on a long cable are dropped, the
    // fastest quadrature edges of the rod are microseconds apart).
    tim2.ccmr1_input()
        .modify(|_, w| w.ic1f().fck_int_n8().ic2f().fck_int_n8());
    // Channel 3 captures Z's rising edge, channel 4 its falling edge (both
    // on TI3: CC4S = 0b10, which the PAC's shared enum names `ti4` after
    // channel 3's view). The mark is the pulse's lower edge: the rising
    // capture counting up, the falling one counting down
    // (`drivers::index::mark_count`), the same in both directions whatever
    // the pulse's width.
    tim2.ccmr2_input().modify(|_, w| {
        w.cc3s()
            .ti3()
            .ic3f()
            .set(0b0011)
            .cc4s()
            .ti4()
            .ic4f()
            .set(0b0011)
    });
    tim2.ccer()
        .modify(|_, w| w.cc3e().set_bit().cc4e().set_bit().cc4p().set_bit());

    let flash = board_flash(dp.FLASH);
    let Ok(store) = Store::new(flash, STORE_BASE, STORE_SLOT) else {
        defmt::error!("the store does not fit the flash");
        fail(&mut led, &mut watchdog)
    };
    // The per-scale tables (16 KiB) live in a zero-initialised static
    // (.bss), never on the stack; the application (3.3 KiB) in another,
    // placed before it starts (so that its start, which reads the store,
    // does not run beside a temporary copy of it on the stack).
    let Some(tables) = TABLES.try_take() else {
        halt()
    };
    let Some(app) = cortex_m::singleton!(
        : App<BoardFlash, &'static mut FrictionInverter> = App::unstarted(store, device_id(), tables, factory())
    ) else {
        halt()
    };
    app.set_board("stm32f411-blackpill");
    app.start();
    // The spare sector erased now, before USB is connected (1 to 2 s with
    // the CPU stalled), so that a compaction while weighing only programs.
    watchdog.feed();
    if app.prepare_store() {
        defmt::info!("store: the spare sector erased at start");
    }
    watchdog.feed();
    // The line's speed is a configuration key (`baud`), taken at start.
    let baud = app.pipeline().config().baud;
    let Ok(serial) = dp.USART1.serial(
        (
            gpioa.pa9,
            gpioa.pa10.into_alternate::<7>().internal_pull_up(true),
        ),
        SerialConfig::default().baudrate(baud.bps()),
        &clocks,
    ) else {
        halt()
    };
    let (mut tx, mut rx) = serial.split();
    // Received bytes go to a queue from the interrupt, so that none is lost
    // while the main loop is busy.
    rx.listen();
    cortex_m::interrupt::free(|cs| RX.borrow(cs).replace(Some(rx)));
    // SAFETY: the handler only touches what the Mutexes guard.
    unsafe { pac::NVIC::unmask(pac::Interrupt::USART1) };

    defmt::info!("elastica scale on STM32F411: running at {=u32} baud", baud);

    // USB: a CDC-ACM port, when the crystal runs (the HSI's 1 % is outside
    // USB's 0.25 %).
    let mut usb = if hse {
        usb_serial(
            USB::new(
                (dp.OTG_FS_GLOBAL, dp.OTG_FS_DEVICE, dp.OTG_FS_PWRCLK),
                (gpioa.pa11, gpioa.pa12),
                &clocks,
            ),
            device_id(),
        )
    } else {
        defmt::warn!("no crystal: USB stays off (USART1 only)");
        None
    };
    let mut line = Line::Usart;
    let mut usb_open = UsbOpen::new();
    let mut feed = FeedRule::new();

    // A reply or a sample's frames are at most a few hundred bytes (I0's
    // 16 lines, a measurement with its guidance and an SIR reading); the
    // queue holds what the line has not taken yet (at 115,200 baud it
    // drains 11 bytes a millisecond).
    let mut out = [0u8; 512];
    let mut queue = TxQueue::<1024>::new();
    let (mut code0, mut code_e) = (0u16, 0u16);
    // The magnets, read every 100 ms (a missing or misplaced magnet sets
    // no error flag on the angle reads): an encoder's samples are invalid
    // while its magnet is bad, and SelfTest says which.
    let (mut magnet0, mut magnet_e) = (MagnetWatch::new(), MagnetWatch::new());
    let mut last_sample = MILLIS.load(Ordering::Relaxed);
    let mut beat = last_sample;
    let mut last_count = qei.count() as i32;
    loop {
        // Fed only while samples advance.
        if feed.feed(last_sample) {
            watchdog.feed();
        }
        if last_sample.wrapping_sub(beat) >= 500 {
            beat = last_sample;
            led.toggle();
        }
        // Host bytes as the interrupt queued them.
        while let Some(b) = next_byte() {
            line = Line::Usart;
            let n = app.on_bytes(last_sample, &[b], &mut out);
            if !queue.push(&out[..n]) {
                app.note_dropped();
            }
        }
        // USB: the device answers the bus (enumeration, control requests)
        // and hands over the bytes the host sent.
        if let Some((dev, serial)) = usb.as_mut() {
            let polled = dev.poll(&mut [serial]);
            if dev.state() == UsbDeviceState::Configured {
                usb_open.dtr(serial.dtr());
            } else {
                usb_open.reset();
            }
            let mut buf = [0u8; 64];
            while polled && let Ok(k) = serial.read(&mut buf) {
                if k == 0 {
                    break;
                }
                line = Line::Usb;
                usb_open.request();
                for &b in &buf[..k] {
                    let n = app.on_bytes(last_sample, &[b], &mut out);
                    if !queue.push(&out[..n]) {
                        app.note_dropped();
                    }
                }
            }
        }
        drain(&mut queue, line, &mut tx, usb.as_mut(), usb_open.is_open());
        if app.take_reset() {
            // Let the Ack go out, then restart the chip.
            while !queue.is_empty() {
                watchdog.feed();
                if let Some((dev, serial)) = usb.as_mut() {
                    dev.poll(&mut [serial]);
                }
                drain(&mut queue, line, &mut tx, usb.as_mut(), usb_open.is_open());
            }
            while tx.flush().is_err() {}
            cortex_m::peripheral::SCB::sys_reset();
        }
        let now = MILLIS.load(Ordering::Relaxed);
        if now.wrapping_sub(last_sample) < SAMPLE_PERIOD_MS {
            // Nothing due: the weighing tables (after start or a new
            // configuration), a step (about 0.26 ms) at a time.
            app.background();
        } else {
            last_sample = now;
            if magnet0.due(now) {
                magnet0.update(enc_psi0.diagnostics());
                magnet_e.update(enc_psie.diagnostics());
                app.report_magnets(magnet0.ok(), magnet_e.ok());
            }
            // TIM2 counts in 32 bits: the count read as signed.
            let count = qei.count() as i32;
            // Reading CCR3 or CCR4 clears its capture flag.
            let sr = tim2.sr().read();
            let rise = sr
                .cc3if()
                .bit_is_set()
                .then(|| tim2.ccr3().read().ccr().bits() as i32);
            let fall = sr
                .cc4if()
                .bit_is_set()
                .then(|| tim2.ccr4().read().ccr().bits() as i32);
            let quad_index = mark_count(last_count, count, rise, fall);
            last_count = count;
            let raw = RawSample {
                psi0: Some(magnet0.vet(sample(&mut enc_psi0, &mut code0))),
                psie: Some(magnet_e.vet(sample(&mut enc_psie, &mut code_e))),
                quad_count: count,
                quad_invalid: 0,
                home_switch: home_switch.is_low(),
                quad_index,
            };
            let n = app.on_sample(now, raw, &mut out);
            if !queue.push(&out[..n]) {
                app.note_dropped();
            }
        }
    }
}

/// The USB device and its CDC-ACM port on the bus `usb`, the serial
/// number `id` in hex (`None`, with the reason logged, if the descriptors
/// do not build).
fn usb_serial(usb: USB, id: u64) -> Option<(UsbDevice<'static, UsbBusType>, UsbSerial)> {
    let memory = USB_MEMORY.try_take()?;
    let bus = USB_BUS.try_init(UsbBus::new(usb, memory))?;
    let digits = USB_SERIAL.try_take()?;
    for (i, d) in digits.iter_mut().enumerate() {
        *d = b"0123456789abcdef"[((id >> (60 - 4 * i)) & 0xf) as usize];
    }
    let number = core::str::from_utf8(digits).ok()?;
    let serial = SerialPort::new_with_store(bus, [0u8; 64], [0u8; 64]);
    let strings = StringDescriptors::default()
        .manufacturer(elastica_proto::usb::MANUFACTURER)
        .product(elastica_proto::usb::PRODUCT)
        .serial_number(number);
    let Ok(builder) = UsbDeviceBuilder::new(
        bus,
        UsbVidPid(elastica_proto::usb::VID, elastica_proto::usb::PID),
    )
    .strings(&[strings]) else {
        defmt::error!("the USB descriptors do not build: USB stays off");
        return None;
    };
    // The board's draw (README.md): the MCU about 30 mA, two AS5048A
    // 15 mA each, the LED, an optical length encoder up to 50 mA.
    let Ok(builder) = builder.max_power(150) else {
        return None;
    };
    let dev = builder.device_class(usbd_serial::USB_CLASS_CDC).build();
    Some((dev, serial))
}

/// Sends what the queue holds on the line the host spoke on last. A USB
/// port no host has open (`usb_open`: DTR, or a request since it fell)
/// takes nothing and keeps nothing: its bytes are dropped rather than
/// held until the queue fills.
fn drain<const N: usize>(
    queue: &mut TxQueue<N>,
    line: Line,
    tx: &mut stm32f4xx_hal::serial::Tx<pac::USART1>,
    usb: Option<&mut (UsbDevice<'static, UsbBusType>, UsbSerial)>,
    usb_open: bool,
) {
    match (line, usb) {
        (Line::Usb, Some((dev, serial))) => {
            if dev.state() == UsbDeviceState::Configured && usb_open {
                queue.drain(|b| serial.write(&[b]).is_ok_and(|n| n == 1));
            } else {
                queue.drain(|_| true);
            }
        }
        _ => queue.drain(|b| tx.write(b).is_ok()),
    }
}

/// The configuration until one is stored: the defaults, homing at the
/// weight's end stop (the incremental encoder counts from 0 at power-up).
fn factory() -> Config {
    Config {
        homing: 1,
        ..Config::default()
    }
}

/// Whether the 25 MHz crystal starts: HSERDY within some 40 ms at the
/// 16 MHz the chip boots on (it takes 2 ms typically). A board without a
/// crystal then runs on the HSI rather than wait for it forever.
fn hse_starts(rcc: &pac::RCC) -> bool {
    rcc.cr().modify(|_, w| w.hseon().set_bit());
    for _ in 0..160_000 {
        if rcc.cr().read().hserdy().bit_is_set() {
            return true;
        }
    }
    rcc.cr().modify(|_, w| w.hseon().clear_bit());
    false
}

/// The flash size (KiB) from the chip's F_SIZE register.
fn flash_kib() -> u16 {
    // SAFETY: F_SIZE, a read-only half-word of the system memory
    // (RM0383 section 24.2).
    unsafe { core::ptr::read_volatile(0x1FFF_7A22 as *const u16) }
}

/// Stops on a fault the log has named: the LED blinks fast, the watchdog
/// is fed (a restart would only fail again).
fn fail(
    led: &mut stm32f4xx_hal::gpio::PC13<stm32f4xx_hal::gpio::Output>,
    watchdog: &mut IndependentWatchdog,
) -> ! {
    loop {
        led.toggle();
        watchdog.feed();
        cortex_m::asm::delay(9_600_000);
    }
}

/// A panic (none is expected: the crates' lints deny them; an index out
/// of bounds is what remains): its place in the log, then a hard fault,
/// where a debugger stops and otherwise the watchdog restarts the board.
/// The message is not formatted: that would link core::fmt's 3 KiB of
/// formatting for text no one reads without a probe, where the file and
/// line tell as much.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    match info.location() {
        Some(l) => defmt::error!("panic at {=str}:{=u32}", l.file(), l.line()),
        None => defmt::error!("panic"),
    }
    cortex_m::asm::udf()
}

/// Stops: the watchdog then restarts the board.
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
