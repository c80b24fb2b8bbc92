#pragma once
// A virtual USB cutter attached *below* libusb: a umockdev testbed holds a fake USB device
// in sysfs (the profile's vendor/product ids, one interface, bulk OUT and bulk IN) and a
// dynamic usbdevfs ioctl handler that feeds the URBs libusb submits into a SimDevice (the
// same device model as on the pty: finite buffer, backpressure, faults, recording).
//
// The process must run with libumockdev-preload.so in LD_PRELOAD (umockdev-wrapper; with
// sanitizers, their runtime first). Create the harness before the first libusb_init().
// All state lives in the harness object; the ioctl handler runs on umockdev's thread and
// a stepping thread runs the motion, both under one mutex.
#include <memory>
#include <string>

#include "simulators/sim_device.hpp"

namespace coverit::simulators {

class UsbSimHarness {
public:
  /// nullptr (with the reason in *error) when umockdev is not preloaded or the profile has
  /// no USB transport.
  static std::unique_ptr<UsbSimHarness> create(const CutterProfile& profile, SimOptions options, std::string* error);
  ~UsbSimHarness();
  UsbSimHarness(const UsbSimHarness&) = delete;
  UsbSimHarness& operator=(const UsbSimHarness&) = delete;

  int bus() const;
  int address() const;
  /// "/dev/bus/usb/BBB/DDD"
  std::string devnode() const;

  SimStats stats() const;
  Recording recording() const;
  bool idle() const;
  bool disconnected() const;
  /// Unplugs the device now: every later ioctl fails with ENODEV, as on a real unplug.
  void unplug();
  /// URB counts seen by the handler (for tests and reports).
  struct UrbStats {
    std::size_t submitted = 0, reaped = 0, discarded = 0, empty_reaps = 0;
  };
  UrbStats urb_stats() const;

  struct State;

private:
  UsbSimHarness() = default;
  std::unique_ptr<State> s_;
};

/// True when libumockdev-preload is active in this process.
bool umockdev_preloaded();

}  // namespace coverit::simulators
