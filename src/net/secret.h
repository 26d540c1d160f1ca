// Secrets shared by the two ends of a link: the steering token (clients) and the simulation secret
// (the simulation's link, Authenticate). Made from the kernel's random source, kept in files only
// their owner can read, compared in time independent of where they differ.
#pragma once

#include <string>
#include <string_view>

namespace iris::net {

// 128 bits from std::random_device, as 32 hex digits.
std::string make_secret();

// A secret as it may be given: 1 to kMaxSecretBytes printable ASCII characters without space, `&`,
// `%`, `#`, `?` or `+` (so that it passes unchanged in a URL). "" when it is one, else what is wrong.
std::string secret_problem(std::string_view secret);

// Whether `given` equals `expected`; the time taken depends on their lengths only, never on where
// they differ, so that a secret cannot be guessed byte by byte. An empty `expected` matches nothing.
bool same_secret(std::string_view given, std::string_view expected);

// The secret in FILE (one line; a trailing newline is dropped). Throws iris::Error with one line
// when the file cannot be read, holds no valid secret, or can be read by others than its owner.
std::string read_secret_file(const std::string& path);

// The secret in FILE when it exists (read_secret_file); otherwise a new one, written to a new FILE
// that only its owner may read (mode 0600). Throws iris::Error with one line.
std::string read_or_make_secret_file(const std::string& path);

}  // namespace iris::net
