#pragma once
// Where `floc serve` listens for a --bind value and which Host names it then accepts: the
// names a browser sends for the addresses it listens on, and nothing else (a page of another
// site that rebinds its own name to this machine sends that name, and is refused).

#include <string>
#include <vector>

#include "serve/http_server.h"

namespace floc {

/// "" when `bind` is something floc serve can listen on (an IPv4 or IPv6 address, or
/// localhost), else one line saying what was given and what is allowed.
std::string bind_problem(const std::string& bind);

/// "" when `name` may be given to --host (a host name or an IP address), else why not.
std::string host_name_problem(const std::string& name);

/// Whether `bind` keeps the session on this machine (127.0.0.0/8, ::1, localhost).
bool is_loopback_bind(const std::string& bind);

/// The addresses to listen on for `bind`: 127.0.0.1 and, where there is IPv6, ::1 for the
/// default 127.0.0.1 and for localhost (both names a browser may try for localhost); else
/// `bind` alone.
std::vector<ListenAddress> listen_addresses(const std::string& bind);

/// The Host values accepted when listening on `listening` at `port`: each address with the
/// port, localhost:PORT beside a loopback one, for 0.0.0.0 or :: every address of this
/// machine's interfaces and its host name; and each of `names` (--host), with the port and
/// without (a reverse proxy on port 80 or 443 sends none).
std::vector<std::string> accepted_hosts(const std::vector<std::string>& listening, int port,
                                        const std::vector<std::string>& names);

/// The address the printed URL names: the one listened on, or 127.0.0.1 / ::1 for
/// 0.0.0.0 / ::.
std::string url_address(const std::string& listening);

/// An address with a port as a URL writes it: "127.0.0.1:8080", "[::1]:8080".
std::string url_authority(const std::string& address, int port);

/// This machine's interface addresses that other machines may reach it by (IPv4, and IPv6
/// unless link-local), without loopback.
std::vector<std::string> network_addresses(bool ipv6);

}  // namespace floc
