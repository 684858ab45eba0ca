#pragma once
// Where the tests and the benchmark start their own roscore: loopback only.

namespace glidr::ros_io {

/// A free TCP port on 127.0.0.1 (the kernel's pick, released again); 0 when none could be had.
int free_loopback_port();

}  // namespace glidr::ros_io
