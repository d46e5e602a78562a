#include "serve/addresses.h"

#include <ifaddrs.h>
#include <netinet/in.h>
#include <unistd.h>

#include <boost/asio/ip/address.hpp>

#include <algorithm>
#include <cctype>

namespace floc {

namespace {

namespace ip = boost::asio::ip;

bool parse(const std::string& text, ip::address& out) {
  boost::system::error_code ec;
  out = ip::make_address(text, ec);
  return !ec;
}

void add(std::vector<std::string>& to, const std::string& value) {
  if (std::find(to.begin(), to.end(), value) == to.end()) to.push_back(value);
}

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::string bind_problem(const std::string& bind) {
  ip::address a;
  if (bind == "localhost" || parse(bind, a)) return {};
  return "got " + bind +
         " (allowed: an IPv4 or IPv6 address, e.g. 127.0.0.1, ::1 or 0.0.0.0, or localhost)";
}

std::string host_name_problem(const std::string& name) {
  const bool ok =
      !name.empty() && name.size() <= 253 && std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == ':' ||
               c == '[' || c == ']';
      });
  if (ok) return {};
  return "got '" + name +
         "' (allowed: a host name or address as a browser's address bar shows it, e.g. "
         "floc.example.org or 192.168.1.5)";
}

bool is_loopback_bind(const std::string& bind) {
  ip::address a;
  return bind == "localhost" || (parse(bind, a) && a.is_loopback());
}

std::vector<ListenAddress> listen_addresses(const std::string& bind) {
  if (bind == "localhost" || bind == "127.0.0.1") return {{"127.0.0.1", true}, {"::1", false}};
  return {{bind, true}};
}

std::vector<std::string> accepted_hosts(const std::vector<std::string>& listening, int port,
                                        const std::vector<std::string>& names) {
  std::vector<std::string> hosts;
  std::string p = std::to_string(port);
  p.insert(p.begin(), ':');
  for (const std::string& at : listening) {
    ip::address a;
    if (!parse(at, a)) continue;
    if (a.is_unspecified()) {  // every interface: the names this machine is reached by
      add(hosts, "127.0.0.1" + p);
      if (a.is_v6()) add(hosts, "[::1]" + p);
      add(hosts, "localhost" + p);
      for (const std::string& n : network_addresses(a.is_v6())) add(hosts, url_authority(n, port));
      char name[256] = {};
      if (::gethostname(name, sizeof name - 1) == 0 && name[0] != '\0')
        add(hosts, lowercase(name) + p);
      continue;
    }
    add(hosts, url_authority(at, port));
    if (a == ip::make_address("127.0.0.1") || a == ip::make_address("::1"))
      add(hosts, "localhost" + p);
  }
  for (const std::string& n : names) {
    add(hosts, lowercase(n) + p);
    add(hosts, lowercase(n));
  }
  return hosts;
}

std::string url_address(const std::string& listening) {
  if (listening == "0.0.0.0") return "127.0.0.1";
  if (listening == "::") return "::1";
  return listening;
}

std::string url_authority(const std::string& address, int port) {
  std::string out;
  if (address.find(':') != std::string::npos) {  // IPv6: in brackets
    out += '[';
    out += address;
    out += ']';
  } else {
    out += address;
  }
  out += ':';
  out += std::to_string(port);
  return out;
}

std::vector<std::string> network_addresses(bool ipv6) {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr) continue;
    if (i->ifa_addr->sa_family == AF_INET) {
      const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
      ip::address_v4::bytes_type b;
      std::copy_n(reinterpret_cast<const unsigned char*>(&in->sin_addr), 4, b.begin());
      const ip::address_v4 a(b);
      if (!a.is_loopback()) add(out, a.to_string());
    } else if (ipv6 && i->ifa_addr->sa_family == AF_INET6) {
      const auto* in = reinterpret_cast<const sockaddr_in6*>(i->ifa_addr);
      ip::address_v6::bytes_type b;
      std::copy_n(reinterpret_cast<const unsigned char*>(&in->sin6_addr), 16, b.begin());
      const ip::address_v6 a(b);
      if (!a.is_loopback() && !a.is_link_local()) add(out, a.to_string());
    }
  }
  ::freeifaddrs(list);
  return out;
}

}  // namespace floc
