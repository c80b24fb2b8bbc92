// The umockdev USB harness: see usb_sim.hpp. libusb (Linux usbfs backend) enumerates the
// fake device from sysfs, opens /dev/bus/usb/BBB/DDD and talks usbdevfs ioctls, which
// umockdev hands to on_ioctl() below. Bulk OUT URBs feed the SimDevice as far as its
// buffer takes bytes (the URB stays in flight while the device is full, like a NAKing
// endpoint); bulk IN URBs complete when the device has answered something.
#include "simulators/usb_sim.hpp"

#include <linux/ioctl.h>
#include <linux/usbdevice_fs.h>
#include <umockdev.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

namespace coverit::simulators {

namespace {

struct Urb {
  UMockdevIoctlData* urb = nullptr;  // our reference to the client's struct usbdevfs_urb
  UMockdevIoctlData* buf = nullptr;  // its buffer (nullptr when empty)
  unsigned char type = 0;
  unsigned char endpoint = 0;
  std::size_t length = 0;
  std::size_t done = 0;  // OUT: bytes the device took
  std::string in;        // IN: bytes for the host
  int status = 0;
};

void release(Urb& u) {
  if (u.buf) umockdev_ioctl_data_unref(u.buf);
  if (u.urb) umockdev_ioctl_data_unref(u.urb);
  u.buf = u.urb = nullptr;
}

std::string hex_le16(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "%02x%02x", v & 0xff, (v >> 8) & 0xff);
  return b;
}
std::string hex8(unsigned v) {
  char b[4];
  std::snprintf(b, sizeof b, "%02x", v & 0xff);
  return b;
}

}  // namespace

struct UsbSimHarness::State {
  State(const CutterProfile& p, SimOptions o) : profile(p), device(p, o) {}
  CutterProfile profile;
  UMockdevTestbed* testbed = nullptr;
  UMockdevIoctlBase* handler = nullptr;
  int bus = 1;
  int address = 7;
  std::string node;

  mutable std::mutex mu;  // everything below
  SimDevice device;
  std::deque<Urb> flying;  // submitted, not complete (in submission order)
  std::deque<Urb> done;    // complete, waiting to be reaped
  bool unplugged = false;
  UrbStats urbs;

  std::atomic<bool> stop{false};
  std::thread stepper;

  bool gone() const { return unplugged || device.disconnected(); }

  // Moves bytes between the in-flight URBs and the device; runs the device. Never touches
  // the client-side URB memory (only the reap handler does, when it hands a URB back).
  void pump(SimClock::time_point now) {
    device.step(now);
    for (auto it = flying.begin(); it != flying.end();) {
      Urb& u = *it;
      bool complete = false;
      if (u.type == USBDEVFS_URB_TYPE_CONTROL) {
        u.status = -EPIPE;  // no control requests are modelled: stall
        complete = true;
      } else if (!(u.endpoint & 0x80)) {
        const std::size_t room = device.accepts();
        const std::size_t n = std::min(room, u.length - u.done);
        if (n > 0 && u.buf) {
          device.receive(std::string_view(reinterpret_cast<const char*>(u.buf->data) + u.done, n), now);
          u.done += n;
        }
        complete = u.done == u.length || device.disconnected();
      }
      if (complete) {
        done.push_back(u);
        it = flying.erase(it);
      } else {
        ++it;
      }
    }
    std::string out = device.take_output();
    if (!out.empty()) pending_in += out;
    for (auto it = flying.begin(); it != flying.end() && !pending_in.empty();) {
      Urb& u = *it;
      if (u.type != USBDEVFS_URB_TYPE_CONTROL && (u.endpoint & 0x80)) {
        const std::size_t n = std::min(u.length, pending_in.size());
        u.in = pending_in.substr(0, n);
        pending_in.erase(0, n);
        done.push_back(u);
        it = flying.erase(it);
      } else {
        ++it;
      }
    }
  }
  std::string pending_in;  // device output no IN URB has taken yet
};

namespace {

using State = UsbSimHarness::State;

void complete_with(UMockdevIoctlClient* c, long result, int err) { umockdev_ioctl_client_complete(c, result, err); }

gboolean on_ioctl(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer user) {
  State& s = *static_cast<State*>(user);
  const unsigned long request = umockdev_ioctl_client_get_request(client);
  UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
  std::unique_lock lock(s.mu);
  const bool reap = request == USBDEVFS_REAPURB || request == USBDEVFS_REAPURBNDELAY;
  if (s.gone() && !reap && request != USBDEVFS_DISCARDURB) {
    // Unplugged: as the kernel does, every request fails; URBs in flight are still reaped
    // (REAP_AFTER_DISCONNECT), with -ESHUTDOWN.
    complete_with(client, -1, ENODEV);
    return TRUE;
  }
  switch (request) {
    case USBDEVFS_GET_CAPABILITIES: {
      UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(std::uint32_t), nullptr);
      if (!d) return FALSE;
      const std::uint32_t caps =
          USBDEVFS_CAP_BULK_CONTINUATION | USBDEVFS_CAP_NO_PACKET_SIZE_LIM | USBDEVFS_CAP_REAP_AFTER_DISCONNECT;
      std::memcpy(d->data, &caps, sizeof caps);
      umockdev_ioctl_data_unref(d);
      complete_with(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_CONNECTINFO: {
      UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_connectinfo), nullptr);
      if (!d) return FALSE;
      usbdevfs_connectinfo ci{};
      ci.devnum = static_cast<unsigned>(s.address);
      ci.slow = 0;
      std::memcpy(d->data, &ci, sizeof ci);
      umockdev_ioctl_data_unref(d);
      complete_with(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_CLAIMINTERFACE:
    case USBDEVFS_RELEASEINTERFACE:
    case USBDEVFS_DISCONNECT_CLAIM:  // auto-detach: no kernel driver to detach, claimed
    case USBDEVFS_SETINTERFACE:
    case USBDEVFS_SETCONFIGURATION:
    case USBDEVFS_CLEAR_HALT:
    case USBDEVFS_RESETEP:
    case USBDEVFS_RESET:
      complete_with(client, 0, 0);
      return TRUE;
    case USBDEVFS_GETDRIVER:
    case USBDEVFS_IOCTL:  // connect/disconnect a kernel driver: there is none
      complete_with(client, -1, ENODATA);
      return TRUE;
    case USBDEVFS_SUBMITURB: {
      UMockdevIoctlData* ud = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), nullptr);
      if (!ud) return FALSE;
      const auto* raw = reinterpret_cast<const usbdevfs_urb*>(ud->data);
      Urb u;
      u.urb = ud;
      u.type = raw->type;
      u.endpoint = raw->endpoint;
      u.length = static_cast<std::size_t>(std::max(0, raw->buffer_length));
      if (u.length > 0) u.buf = umockdev_ioctl_data_resolve(ud, offsetof(usbdevfs_urb, buffer), u.length, nullptr);
      if (u.type != USBDEVFS_URB_TYPE_CONTROL && u.type != USBDEVFS_URB_TYPE_BULK) {
        release(u);
        complete_with(client, -1, EINVAL);
        return TRUE;
      }
      ++s.urbs.submitted;
      s.flying.push_back(u);
      complete_with(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_DISCARDURB: {
      unsigned long addr = 0;
      std::memcpy(&addr, arg->data, sizeof addr);
      auto it = std::find_if(s.flying.begin(), s.flying.end(), [&](const Urb& u) { return u.urb->client_addr == addr; });
      if (it == s.flying.end()) {
        complete_with(client, -1, EINVAL);
        return TRUE;
      }
      it->status = -ENOENT;  // reaped as cancelled, with what the device took so far
      s.done.push_back(*it);
      s.flying.erase(it);
      ++s.urbs.discarded;
      complete_with(client, 0, 0);
      return TRUE;
    }
    case USBDEVFS_REAPURB:
    case USBDEVFS_REAPURBNDELAY: {
      if (!s.gone()) s.pump(SimClock::now());
      if (s.gone()) {
        for (Urb& f : s.flying) {
          f.status = -ESHUTDOWN;
          s.done.push_back(f);
        }
        s.flying.clear();
        if (s.done.empty()) {
          lock.unlock();
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
          complete_with(client, -1, ENODEV);
          return TRUE;
        }
      }
      if (s.done.empty()) {
        ++s.urbs.empty_reaps;
        lock.unlock();
        // The fake node always polls ready: without a pause libusb would spin on reaps.
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        complete_with(client, -1, EAGAIN);
        return TRUE;
      }
      Urb u = s.done.front();
      s.done.pop_front();
      auto* raw = reinterpret_cast<usbdevfs_urb*>(u.urb->data);
      raw->status = u.status;
      if (u.endpoint & 0x80) {
        raw->actual_length = static_cast<int>(u.in.size());
        if (u.buf && !u.in.empty()) std::memcpy(u.buf->data, u.in.data(), u.in.size());
      } else {
        raw->actual_length = static_cast<int>(u.type == USBDEVFS_URB_TYPE_CONTROL ? 0 : u.done);
      }
      UMockdevIoctlData* ptr = umockdev_ioctl_data_resolve(arg, 0, sizeof(void*), nullptr);
      if (!ptr) {
        release(u);
        return FALSE;
      }
      umockdev_ioctl_data_set_ptr(ptr, 0, u.urb);
      umockdev_ioctl_data_unref(ptr);
      ++s.urbs.reaped;
      complete_with(client, 0, 0);
      release(u);
      return TRUE;
    }
    default:
      complete_with(client, -1, ENOTTY);
      return TRUE;
  }
}

}  // namespace

bool umockdev_preloaded() {
  // umockdev_in_mock_environment() of 0.17 answers false under umockdev-wrapper: look at
  // what is mapped instead.
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);)
    if (line.find("libumockdev-preload") != std::string::npos) return true;
  return false;
}

std::unique_ptr<UsbSimHarness> UsbSimHarness::create(const CutterProfile& profile, SimOptions options, std::string* error) {
  auto fail = [&](std::string m) -> std::unique_ptr<UsbSimHarness> {
    if (error) *error = std::move(m);
    return nullptr;
  };
  if (!profile.usb || !profile.usb->product_id) return fail(profile.id + ": the profile names no USB vendor and product id");
  if (!umockdev_preloaded())
    return fail("umockdev is not preloaded: run under umockdev-wrapper (LD_PRELOAD=libumockdev-preload.so.0)");
  std::unique_ptr<UsbSimHarness> h(new UsbSimHarness());
  h->s_ = std::make_unique<State>(profile, options);
  State& s = *h->s_;
  char node[64];
  std::snprintf(node, sizeof node, "/dev/bus/usb/%03d/%03d", s.bus, s.address);
  s.node = node;

  s.testbed = umockdev_testbed_new();
  s.handler = umockdev_ioctl_base_new();
  g_signal_connect(s.handler, "handle-ioctl", G_CALLBACK(on_ioctl), &s);
  GError* gerr = nullptr;
  if (!umockdev_testbed_attach_ioctl(s.testbed, s.node.c_str(), s.handler, &gerr)) {
    std::string m = std::string("umockdev: cannot attach the ioctl handler: ") + (gerr ? gerr->message : "?");
    if (gerr) g_error_free(gerr);
    return fail(m);
  }
  const auto& u = *profile.usb;
  // Device (18), configuration (9), interface (9), bulk OUT and bulk IN (7 each); no strings.
  const std::string descriptors = "12010002000000" "40" + hex_le16(u.vendor_id) + hex_le16(*u.product_id) +
                                  "0001" "000000" "01" +
                                  "09022000010100" "8032" +
                                  "0904" + hex8(static_cast<unsigned>(u.interface_number)) + "0002ff0000" "00" +
                                  "0705" + hex8(u.endpoint_out) + "02" "0002" "00" +
                                  "0705" + hex8(u.endpoint_in) + "02" "0002" "00";
  char busdir[16];
  std::snprintf(busdir, sizeof busdir, "%d-1", s.bus);
  std::string rec;
  rec += "P: /devices/pci0000:00/0000:00:14.0/usb" + std::to_string(s.bus) + "/" + busdir + "\n";
  rec += "N: " + s.node.substr(5) + "\n";
  rec += "E: SUBSYSTEM=usb\nE: DEVTYPE=usb_device\nE: DRIVER=usb\n";
  rec += "E: DEVNAME=" + s.node + "\n";
  char num[16];
  std::snprintf(num, sizeof num, "%03d", s.bus);
  rec += std::string("E: BUSNUM=") + num + "\n";
  std::snprintf(num, sizeof num, "%03d", s.address);
  rec += std::string("E: DEVNUM=") + num + "\n";
  rec += "A: busnum=" + std::to_string(s.bus) + "\\n\n";
  rec += "A: devnum=" + std::to_string(s.address) + "\\n\n";
  rec += "A: bConfigurationValue=1\\n\n";
  rec += "A: speed=480\\n\n";
  rec += "H: descriptors=" + descriptors + "\n";
  if (!umockdev_testbed_add_from_string(s.testbed, rec.c_str(), &gerr)) {
    std::string m = std::string("umockdev: cannot add the device: ") + (gerr ? gerr->message : "?");
    if (gerr) g_error_free(gerr);
    return fail(m);
  }
  s.stepper = std::thread([&s] {
    while (!s.stop) {
      {
        std::lock_guard lock(s.mu);
        if (!s.gone()) s.pump(SimClock::now());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  return h;
}

UsbSimHarness::~UsbSimHarness() {
  if (!s_) return;
  s_->stop = true;
  if (s_->stepper.joinable()) s_->stepper.join();
  if (s_->testbed && s_->handler) umockdev_testbed_detach_ioctl(s_->testbed, s_->node.c_str(), nullptr);
  if (s_->handler) g_object_unref(s_->handler);
  if (s_->testbed) g_object_unref(s_->testbed);
  std::lock_guard lock(s_->mu);
  for (auto& u : s_->flying) release(u);
  for (auto& u : s_->done) release(u);
}

int UsbSimHarness::bus() const { return s_->bus; }
int UsbSimHarness::address() const { return s_->address; }
std::string UsbSimHarness::devnode() const { return s_->node; }

SimStats UsbSimHarness::stats() const {
  std::lock_guard lock(s_->mu);
  return s_->device.stats();
}
Recording UsbSimHarness::recording() const {
  std::lock_guard lock(s_->mu);
  return s_->device.recording();
}
bool UsbSimHarness::idle() const {
  std::lock_guard lock(s_->mu);
  return s_->device.idle();
}
bool UsbSimHarness::disconnected() const {
  std::lock_guard lock(s_->mu);
  return s_->gone();
}
void UsbSimHarness::unplug() {
  std::lock_guard lock(s_->mu);
  s_->unplugged = true;
}
UsbSimHarness::UrbStats UsbSimHarness::urb_stats() const {
  std::lock_guard lock(s_->mu);
  return s_->urbs;
}

}  // namespace coverit::simulators
