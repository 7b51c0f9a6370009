#pragma once
// Checkpoints: the whole state that crosses steps of an ImplicitEuler run on a model, written to a
// binary file and read back into a fresh integrator built from the same inputs, so that the resumed
// run continues bit for bit (==, not a tolerance) as the run that wrote it:
//
//   save_checkpoint(path, sim, extra, "scene");   // after step k (drops sim's cached factors)
//   ...  // fresh model + integrator from the same inputs, same fixed DOFs / constraints / contact
//   std::vector<double> extra = load_checkpoint(path, sim2);  // then step: sim2 == sim, bit for bit
//
// What carries state (each part restored exactly):
//   integrator   q_n, v_n, t_n, accepted step count, the projection memory's counter, the hard
//                constraints' multipliers (IntegratorState, integrate/implicit_euler.hpp);
//   model        the rod frames' stored tangents and reference directors, then every
//                StatefulEnergyTerm's state in term order (ElasticModel::save_state): a DER joint's
//                reference twist, a point / curve connection stencil's incremental angle delta_old;
//   contact      the stage's words (ContactStage::save_state; Bridson: the first-call flag and the
//                excluded initially intersecting pairs);
//   extra        the caller's doubles, returned by load_checkpoint (SceneSimulation: frame counter,
//                the run's statistics and check state).
// A cached numeric factor (IntegratorOptions::reuse_factorization) cannot be saved: save_checkpoint
// drops the saving integrator's (ImplicitEuler::drop_factorizations) and load_checkpoint the loading
// one's, so both runs factorise afresh at their next Newton system. With reuse_factorization the
// resumed run therefore equals the run that wrote the checkpoint, not one that never wrote any; with
// it off (the default) dropping a factor changes nothing, and the resumed run equals any
// uninterrupted run.
//
// File format (version 1; every number in the writing machine's byte order, which the byte-order
// mark checks; u64 / i64 / f64 are 8 bytes, IEEE 754 doubles copied bit for bit):
//   header   char[8] "ANYDIMCK", u32 version, u32 byte-order mark 0x01020304,
//            u64 vertices, u64 angles (rod edges), u64 DOFs (3 vertices + angles), u64 fixed DOFs,
//            u64 P = 1 + term count, u64 state size per part [P] (doubles; part 0 the rod frames),
//            u64 fingerprint, u64 multipliers, u64 contact stage (0 none, 1 present),
//            u64 contact words, u64 extra doubles, u64 label bytes, char label[label bytes],
//            u64 payload bytes, u64 payload checksum;
//   payload  f64 time, i64 steps, i64 steps since projection, f64 q[DOFs], f64 v[DOFs],
//            f64 multipliers[..], f64 model state[sum of the part sizes], u64 contact[..],
//            f64 extra[..];
// so payload bytes = 8 (3 + 2 DOFs + multipliers + sum of part sizes + contact words + extra). The
// fingerprint is FNV-1a 64 over the counts above, every term's stencil count, the bits of the
// lumped masses and of the initial DOFs, and the fixed-DOF mask; the checksum is FNV-1a 64 over the
// payload bytes. The label is free text (SceneSimulation: the scene's name), quoted in errors.
//
// Errors: a file that cannot be opened or written, is not a checkpoint (magic), has another version
// or byte order, is truncated, has trailing bytes, or fails its checksum is an io_error naming the
// file and the byte offset; a checkpoint of another model (a count, a part's state size, the contact
// stage's presence or the fingerprint differs) is an input_error naming the first mismatch, the
// checkpoint's label and both values; nothing is changed by a load that raises. The write goes to
// <path>.tmp and is renamed over <path> (atomic on POSIX), so a run killed while writing leaves the
// previous checkpoint intact.
#include <anydim/core/errors.hpp>
#include <anydim/integrate/implicit_euler.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace anydim {

inline constexpr std::uint32_t checkpoint_version = 1;

/// What a checkpoint's header holds (see the header comment).
struct CheckpointHeader {
  std::uint64_t vertices = 0, angles = 0, dofs = 0, fixed_dofs = 0;
  std::vector<std::uint64_t> state_sizes; // per part: [0] rod frames, [1 + i] term i
  std::uint64_t fingerprint = 0;
  std::uint64_t multipliers = 0;
  std::uint64_t contact = 0, contact_words = 0;
  std::uint64_t extra = 0;
  std::string label;
  std::uint64_t payload_bytes = 0, checksum = 0;
  std::uint64_t header_bytes = 0; // where the payload starts
};

namespace detail {

constexpr std::array<char, 8> checkpoint_magic{'A', 'N', 'Y', 'D', 'I', 'M', 'C', 'K'};
constexpr std::uint32_t checkpoint_byte_order = 0x01020304u;

/// FNV-1a 64 over bytes, continued from h.
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

/// Appends plain values to a byte buffer.
struct CheckpointWriter {
  std::vector<char> bytes;
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put_doubles(std::span<const double> v) {
    const auto* p = reinterpret_cast<const char*>(v.data());
    bytes.insert(bytes.end(), p, p + v.size_bytes());
  }
  void put_words(std::span<const std::uint64_t> v) {
    const auto* p = reinterpret_cast<const char*>(v.data());
    bytes.insert(bytes.end(), p, p + v.size_bytes());
  }
};

/// Reads plain values from a byte buffer; running out is an io_error naming the file and offset.
struct CheckpointReader {
  const std::vector<char>* bytes;
  std::size_t at = 0;
  const std::string* file;
  const char* part;
  void need(std::uint64_t n) const {
    if (n > bytes->size() - at)
      raise<io_error>("checkpoint ", *file, ": truncated in the ", part, " at byte ", at, " (needs ", n,
                      " more bytes, the file has ", bytes->size(), ")");
  }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes->data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  void get_doubles(std::span<double> out) {
    need(out.size_bytes());
    if (out.empty()) return; // an empty span's data() may be null: memcpy must not see it
    std::memcpy(out.data(), bytes->data() + at, out.size_bytes());
    at += out.size_bytes();
  }
  void get_words(std::span<std::uint64_t> out) {
    need(out.size_bytes());
    if (out.empty()) return; // an empty span's data() may be null: memcpy must not see it
    std::memcpy(out.data(), bytes->data() + at, out.size_bytes());
    at += out.size_bytes();
  }
};

inline std::vector<char> read_checkpoint_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) raise<io_error>("checkpoint ", path.string(), ": cannot open the file");
  std::vector<char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) raise<io_error>("checkpoint ", path.string(), ": read failed");
  return b;
}

inline CheckpointHeader parse_checkpoint_header(const std::vector<char>& b, const std::string& file) {
  CheckpointReader r{&b, 0, &file, "header"};
  r.need(checkpoint_magic.size());
  if (!std::equal(checkpoint_magic.begin(), checkpoint_magic.end(), b.begin()))
    raise<io_error>("checkpoint ", file, ": not an anydim checkpoint (no \"ANYDIMCK\" at byte 0)");
  r.at = checkpoint_magic.size();
  const auto version = r.get<std::uint32_t>();
  if (version != checkpoint_version)
    raise<io_error>("checkpoint ", file, ": format version ", version, ", this build reads version ",
                    checkpoint_version);
  if (r.get<std::uint32_t>() != checkpoint_byte_order)
    raise<io_error>("checkpoint ", file, ": written on a machine of the other byte order");
  CheckpointHeader h;
  h.vertices = r.get<std::uint64_t>();
  h.angles = r.get<std::uint64_t>();
  h.dofs = r.get<std::uint64_t>();
  h.fixed_dofs = r.get<std::uint64_t>();
  const auto parts = r.get<std::uint64_t>();
  r.need(8 * std::min<std::uint64_t>(parts, b.size())); // a garbage count reads as truncation
  h.state_sizes.resize(static_cast<std::size_t>(parts));
  r.get_words(h.state_sizes);
  h.fingerprint = r.get<std::uint64_t>();
  h.multipliers = r.get<std::uint64_t>();
  h.contact = r.get<std::uint64_t>();
  h.contact_words = r.get<std::uint64_t>();
  h.extra = r.get<std::uint64_t>();
  const auto label = r.get<std::uint64_t>();
  r.need(label);
  h.label.assign(b.data() + r.at, static_cast<std::size_t>(label));
  r.at += static_cast<std::size_t>(label);
  h.payload_bytes = r.get<std::uint64_t>();
  h.checksum = r.get<std::uint64_t>();
  h.header_bytes = r.at;
  // the payload size the counts imply (a count above 2^48 words is garbage: no overflow below)
  constexpr std::uint64_t limit = std::uint64_t{1} << 48;
  std::uint64_t words = 3;
  bool sane = h.contact <= 1 && h.state_sizes.size() < limit;
  auto add = [&](std::uint64_t n) {
    sane = sane && n < limit;
    if (sane) words += n;
  };
  for (std::uint64_t n : {h.dofs, h.dofs, h.multipliers, h.contact_words, h.extra})
    add(n);
  for (std::uint64_t n : h.state_sizes)
    add(n);
  if (!sane || h.payload_bytes != 8 * words)
    raise<io_error>("checkpoint ", file, ": corrupt header (payload of ", h.payload_bytes,
                    " bytes where its counts give ", 8 * words, ")");
  return h;
}

/// The model-dependent numbers of a checkpoint (the header fields that a load compares).
template <class Model>
CheckpointHeader checkpoint_counts(const ImplicitEuler<Model>& sim) {
  const Model& m = sim.model();
  CheckpointHeader h;
  h.vertices = static_cast<std::uint64_t>(m.layout().vertices);
  h.angles = static_cast<std::uint64_t>(m.layout().angles);
  h.dofs = static_cast<std::uint64_t>(m.layout().size());
  std::vector<char> fixed(static_cast<std::size_t>(m.layout().size()));
  for (int d = 0; d < m.layout().size(); ++d) {
    fixed[static_cast<std::size_t>(d)] = sim.is_fixed(d) ? 1 : 0;
    h.fixed_dofs += sim.is_fixed(d) ? 1 : 0;
  }
  for (std::size_t n : m.state_sizes())
    h.state_sizes.push_back(n);
  h.contact = sim.contact_stage() ? 1 : 0;
  std::uint64_t f = fnv1a(&h.vertices, 8);
  for (std::uint64_t v : {h.angles, h.dofs, h.fixed_dofs, static_cast<std::uint64_t>(h.state_sizes.size())})
    f = fnv1a(&v, 8, f);
  for (std::uint64_t v : h.state_sizes)
    f = fnv1a(&v, 8, f);
  m.for_each_term([&](const auto& t) {
    const auto n = static_cast<std::uint64_t>(t.size());
    f = fnv1a(&n, 8, f);
  });
  f = fnv1a(m.mass().data(), static_cast<std::size_t>(m.mass().size()) * sizeof(double), f);
  f = fnv1a(m.initial_dofs().data(), static_cast<std::size_t>(m.initial_dofs().size()) * sizeof(double), f);
  f = fnv1a(fixed.data(), fixed.size(), f);
  h.fingerprint = f;
  return h;
}

/// input_error naming the first difference between a checkpoint's header and the model's numbers.
inline void check_checkpoint_model(const CheckpointHeader& c, const CheckpointHeader& m,
                                   const std::string& file) {
  const std::string of = " (checkpoint " + file + (c.label.empty() ? "" : " of \"" + c.label + "\"") + ")";
  auto differ = [&](const char* what, std::uint64_t in_file, std::uint64_t in_model) {
    if (in_file != in_model)
      raise<input_error>("checkpoint of another model: ", what, " ", in_file, " in the checkpoint, ",
                         in_model, " in this model", of);
  };
  differ("vertices", c.vertices, m.vertices);
  differ("rod edges (angle DOFs)", c.angles, m.angles);
  differ("DOFs", c.dofs, m.dofs);
  differ("fixed DOFs", c.fixed_dofs, m.fixed_dofs);
  differ("state parts (1 + energy terms)", c.state_sizes.size(), m.state_sizes.size());
  for (std::size_t i = 0; i < c.state_sizes.size(); ++i) {
    const std::string what = i == 0 ? std::string("rod frame state (doubles)")
                                    : "state of energy term " + std::to_string(i - 1) + " (doubles)";
    differ(what.c_str(), c.state_sizes[i], m.state_sizes[i]);
  }
  differ("contact stage (0 none, 1 present)", c.contact, m.contact);
  if (c.fingerprint != m.fingerprint)
    raise<input_error>("checkpoint of another model: the counts agree but the fingerprint (stencil counts, "
                       "lumped masses, initial DOFs, fixed DOFs) differs",
                       of);
}

} // namespace detail

/// The header of the checkpoint at `path` (io_error when it is not a readable checkpoint header).
inline CheckpointHeader read_checkpoint_header(const std::filesystem::path& path) {
  return detail::parse_checkpoint_header(detail::read_checkpoint_file(path), path.string());
}

/// Writes sim's state (and the caller's `extra` doubles, and `label`) to `path` through <path>.tmp
/// and a rename; drops sim's cached factors (see the header comment). Returns the file's size in
/// bytes. io_error when the file cannot be written.
template <class Model>
std::uint64_t save_checkpoint(const std::filesystem::path& path, ImplicitEuler<Model>& sim,
                              std::span<const double> extra = {}, std::string_view label = {}) {
  const Model& m = sim.model();
  const IntegratorState st = sim.saved_state();
  std::vector<double> model_state(m.state_size());
  m.save_state(model_state);
  const std::vector<std::uint64_t> contact =
      sim.contact_stage() ? sim.contact_stage()->save_state() : std::vector<std::uint64_t>{};
  detail::CheckpointWriter p;
  p.put(st.time);
  p.put(st.steps);
  p.put(st.since_projection);
  p.put_doubles(std::span<const double>(st.q.data(), static_cast<std::size_t>(st.q.size())));
  p.put_doubles(std::span<const double>(st.v.data(), static_cast<std::size_t>(st.v.size())));
  p.put_doubles(
      std::span<const double>(st.multipliers.data(), static_cast<std::size_t>(st.multipliers.size())));
  p.put_doubles(model_state);
  p.put_words(contact);
  p.put_doubles(extra);

  const CheckpointHeader c = detail::checkpoint_counts(sim);
  detail::CheckpointWriter h;
  h.bytes.insert(h.bytes.end(), detail::checkpoint_magic.begin(), detail::checkpoint_magic.end());
  h.put(checkpoint_version);
  h.put(detail::checkpoint_byte_order);
  for (std::uint64_t v : {c.vertices, c.angles, c.dofs, c.fixed_dofs, std::uint64_t(c.state_sizes.size())})
    h.put(v);
  h.put_words(c.state_sizes);
  for (std::uint64_t v :
       {c.fingerprint, std::uint64_t(st.multipliers.size()), c.contact, std::uint64_t(contact.size()),
        std::uint64_t(extra.size()), std::uint64_t(label.size())})
    h.put(v);
  h.bytes.insert(h.bytes.end(), label.begin(), label.end());
  h.put(std::uint64_t(p.bytes.size()));
  h.put(detail::fnv1a(p.bytes.data(), p.bytes.size()));

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) raise<io_error>("checkpoint ", tmp.string(), ": cannot open the file for writing");
    o.write(h.bytes.data(), static_cast<std::streamsize>(h.bytes.size()));
    o.write(p.bytes.data(), static_cast<std::streamsize>(p.bytes.size()));
    o.flush();
    o.close();
    if (!o) raise<io_error>("checkpoint ", tmp.string(), ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    raise<io_error>("checkpoint ", path.string(), ": cannot replace it with ", tmp.string(), " (",
                    ec.message(), ")");
  sim.drop_factorizations();
  return h.bytes.size() + p.bytes.size();
}

/// Restores sim (built from the same inputs as the saving run's: model, fixed and scripted DOFs,
/// constraints, contact stage) from the checkpoint at `path` and returns its extra doubles; see the
/// header comment for the errors. sim is unchanged when this raises.
template <class Model>
std::vector<double> load_checkpoint(const std::filesystem::path& path, ImplicitEuler<Model>& sim) {
  const std::string file = path.string();
  const std::vector<char> b = detail::read_checkpoint_file(path);
  const CheckpointHeader h = detail::parse_checkpoint_header(b, file);
  detail::check_checkpoint_model(h, detail::checkpoint_counts(sim), file);
  if (b.size() - h.header_bytes < h.payload_bytes)
    raise<io_error>("checkpoint ", file, ": truncated: ", b.size(), " bytes where the header announces ",
                    h.header_bytes + h.payload_bytes);
  if (b.size() - h.header_bytes > h.payload_bytes)
    raise<io_error>("checkpoint ", file, ": ", b.size() - h.header_bytes - h.payload_bytes,
                    " trailing bytes after the payload (", h.header_bytes + h.payload_bytes, " expected)");
  if (detail::fnv1a(b.data() + h.header_bytes, static_cast<std::size_t>(h.payload_bytes)) != h.checksum)
    raise<io_error>("checkpoint ", file, ": corrupt (the payload's checksum differs from the header's)");
  detail::CheckpointReader r{&b, static_cast<std::size_t>(h.header_bytes), &file, "payload"};
  IntegratorState st;
  st.time = r.get<double>();
  st.steps = r.get<std::int64_t>();
  st.since_projection = r.get<std::int64_t>();
  const auto n = static_cast<Eigen::Index>(h.dofs);
  st.q.resize(n);
  st.v.resize(n);
  st.multipliers.resize(static_cast<Eigen::Index>(h.multipliers));
  r.get_doubles(std::span<double>(st.q.data(), static_cast<std::size_t>(n)));
  r.get_doubles(std::span<double>(st.v.data(), static_cast<std::size_t>(n)));
  r.get_doubles(std::span<double>(st.multipliers.data(), static_cast<std::size_t>(h.multipliers)));
  std::vector<double> model_state(sim.model().state_size());
  r.get_doubles(model_state);
  std::vector<std::uint64_t> contact(static_cast<std::size_t>(h.contact_words));
  r.get_words(contact);
  std::vector<double> extra(static_cast<std::size_t>(h.extra));
  r.get_doubles(extra);
  // apply: the integrator first (it validates without changing anything on failure), then the parts
  // that cannot fail on sizes checked above
  const IntegratorState before = sim.saved_state();
  sim.restore_state(st);
  try {
    if (sim.contact_stage()) sim.contact_stage()->load_state(contact);
  } catch (...) {
    sim.restore_state(before);
    throw;
  }
  sim.model().load_state(model_state);
  return extra;
}

} // namespace anydim
