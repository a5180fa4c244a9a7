// The SocketCAN link's start-up errors as this machine's kernel gives them. Where the kernel
// has no CAN (socket(PF_CAN) fails), opening any interface gives issue 13's message; where it
// has CAN, an interface that does not exist is named. Frames, filters and error frames need a
// kernel CAN stack: tests/can_vm runs those under qemu on vcan.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <string>

#include "daemon/rig/can_codec.hpp"
#include "daemon/rig/socketcan_link.hpp"

namespace ambd::daemon::can {
namespace {

// Whether this kernel has AF_CAN raw sockets, asked the kernel directly.
bool kernel_has_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd >= 0) {
    ::close(fd);
    return true;
  }
  return !(errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT);
}

TEST(SocketCanLink, OpeningSaysWhatTheMachineLacks) {
  SocketCanConfig config;
  config.interface = "ambdnocan0";  // no machine has it
  config.accept_ids = frames_sent_by(Node::kRig, Variant::kClassic);
  if (!kernel_has_can()) {
    try {
      SocketCanLink link(config);
      FAIL() << "opened a CAN link on a kernel without AF_CAN";
    } catch (const CanUnavailableError& e) {
      EXPECT_STREQ(e.what(),
                   "AF_CAN not available: load can, can_raw and your adapter's driver, or use "
                   "the sim rig");
    }
  } else {
    try {
      SocketCanLink link(config);
      FAIL() << "opened a CAN link on an interface that does not exist";
    } catch (const CanInterfaceError& e) {
      EXPECT_STREQ(e.what(), "ambdnocan0: no such CAN interface");
    }
  }
}

TEST(SocketCanLink, BothStartUpErrorsAreSetupErrors) {
  SocketCanConfig config;
  config.interface = "ambdnocan0";
  EXPECT_THROW(SocketCanLink{config}, SocketCanSetupError);
  EXPECT_THROW((void)open_socketcan_link(config), SocketCanSetupError);
}

TEST(SocketCanLink, RefusesAnInterfaceNameTheKernelCannotHold) {
  SocketCanConfig config;
  config.interface = "a-name-of-sixteen";
  try {
    SocketCanLink link(config);
    FAIL() << "took a 17-character interface name";
  } catch (const CanInterfaceError& e) {
    EXPECT_NE(std::string(e.what()).find("a-name-of-sixteen"), std::string::npos) << e.what();
  }
}

TEST(SocketCanLink, TheRigAcceptsTheRigsFramesOfItsVariant) {
  for (const Variant variant : {Variant::kClassic, Variant::kFd}) {
    const auto ids = frames_sent_by(Node::kRig, variant);
    ASSERT_FALSE(ids.empty());
    std::size_t rig_frames = 0;
    for (const FrameLayout& layout : all_layouts()) {
      const bool listed = std::find(ids.begin(), ids.end(), layout.frame.id) != ids.end();
      const bool wanted = layout.frame.sender == Node::kRig && layout.frame.variant == variant;
      EXPECT_EQ(listed, wanted) << layout.frame.name;
      rig_frames += wanted ? 1 : 0;
    }
    EXPECT_EQ(ids.size(), rig_frames);
  }
  // ambd's own commands are not among them: the kernel drops what we would only echo.
  const auto classic = frames_sent_by(Node::kRig, Variant::kClassic);
  EXPECT_EQ(std::count(classic.begin(), classic.end(), 0x100u), 0);
  EXPECT_EQ(std::count(classic.begin(), classic.end(), 0x110u), 1);
}

}  // namespace
}  // namespace ambd::daemon::can
