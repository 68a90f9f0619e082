#include "csqmi/sim/map_history.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "csqmi/core/atomic_file.hpp"
#include "csqmi/core/error.hpp"

namespace csqmi::sim {

namespace {
constexpr char kMagic[8] = {'C', 'S', 'Q', 'M', 'I', 'M', 'H', '1'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kHeaderBytes = 48;

template <class T>
void put(std::ostream& os, const T& v) {
  os.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void putArray(std::ostream& os, const std::vector<T>& v) {
  if (!v.empty()) os.write(reinterpret_cast<const char*>(v.data()), sizeof(T) * v.size());
}

// Reads sections of a byte buffer, naming the file and the section when it is too short.
class Reader {
 public:
  Reader(const std::string& path, const std::vector<char>& bytes) : path_(path), b_(bytes) {}
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void getArray(std::vector<T>* v, uint64_t n, const char* what) {
    if (n > (b_.size() - pos_) / sizeof(T)) {
      throw ParseError(path_, 0,
                       std::string("truncated: the ") + what + " section needs " +
                           std::to_string(n * sizeof(T)) + " bytes at offset " +
                           std::to_string(pos_) + ", the file has " +
                           std::to_string(b_.size() - pos_) + " left");
    }
    v->resize(static_cast<size_t>(n));
    if (n > 0) std::memcpy(v->data(), b_.data() + pos_, static_cast<size_t>(n) * sizeof(T));
    pos_ += static_cast<size_t>(n) * sizeof(T);
  }
  void skipTo(size_t offset, const char* what) {
    need(offset > pos_ ? offset - pos_ : 0, what);
    pos_ = offset;
  }
  [[nodiscard]] size_t pos() const { return pos_; }

 private:
  void need(size_t n, const char* what) const {
    if (b_.size() - pos_ < n) {
      throw ParseError(
          path_, 0,
          std::string("truncated at offset ") + std::to_string(pos_) + " (reading " + what + ")");
    }
  }
  const std::string& path_;
  const std::vector<char>& b_;
  size_t pos_ = 0;
};
}  // namespace

size_t MapHistory::timesUpTo(double t_s) const {
  return static_cast<size_t>(std::upper_bound(times_s.begin(), times_s.end(), t_s) -
                             times_s.begin());
}

std::vector<uint8_t> MapHistory::occupiedAt(double t_s) const {
  const size_t n_t = timesUpTo(t_s);
  std::vector<uint8_t> occ(keys.size(), 0);
  for (size_t i = 0; i < keys.size(); ++i) occ[i] = known_at[i] < n_t ? first_occupied[i] : 0;
  for (size_t f = 0; f < flip_cell.size() && flip_at[f] < n_t; ++f) occ[flip_cell[f]] ^= 1;
  return occ;
}

MapHistory::Counts MapHistory::countsAt(double t_s) const {
  const size_t n_t = timesUpTo(t_s);
  Counts c;
  for (size_t i = 0; i < keys.size(); ++i) c.known += known_at[i] < n_t ? 1 : 0;
  const std::vector<uint8_t> occ = occupiedAt(t_s);
  for (uint8_t o : occ) c.occupied += o;
  return c;
}

void MapHistory::validate(const std::string& where) const {
  auto fail = [&](const std::string& what) { throw ParseError(where, 0, what); };
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) fail("resolution is not positive");
  const size_t n = keys.size();
  if (known_at.size() != n || first_occupied.size() != n) {
    fail("per-cell arrays have different sizes");
  }
  if (flip_cell.size() != flip_at.size()) fail("flip arrays have different sizes");
  for (size_t i = 0; i < times_s.size(); ++i) {
    if (!std::isfinite(times_s[i]) || (i > 0 && !(times_s[i] > times_s[i - 1]))) {
      fail("recording time " + std::to_string(i) + " is not finite or not ascending");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (known_at[i] >= times_s.size())
      fail("cell " + std::to_string(i) + ": known_at out of range");
    if (first_occupied[i] > 1) fail("cell " + std::to_string(i) + ": first_occupied is not 0/1");
    if (!mapping::isValidKey(keys[i])) fail("cell " + std::to_string(i) + ": key out of range");
  }
  for (size_t f = 0; f < flip_cell.size(); ++f) {
    if (flip_cell[f] >= n) fail("flip " + std::to_string(f) + ": cell out of range");
    if (flip_at[f] >= times_s.size()) fail("flip " + std::to_string(f) + ": time out of range");
    if (f > 0 && flip_at[f] < flip_at[f - 1]) fail("flips are not in time order");
    if (flip_at[f] <= known_at[flip_cell[f]]) {
      fail("flip " + std::to_string(f) + " is not after its cell became known");
    }
  }
}

MapHistoryRecorder::MapHistoryRecorder(mapping::OccupancyMap& map, double t0_s) {
  history_.resolution_m = map.resolution();
  if (!map.changeLogging()) map.setChangeLogging(true);
  cursor_ = map.changeLogEnd();
  if (map.numKnown() > 0) {
    history_.times_s.push_back(t0_s);
    map.forEachKnown(
        [&](const mapping::VoxelKey& k, float v) { note(k, map.stateOfLogOdds(v), 0); });
  }
}

void MapHistoryRecorder::note(const mapping::VoxelKey& k, mapping::CellState s,
                              uint32_t time_index) {
  if (s == mapping::CellState::kUnknown) return;  // (never happens during a run)
  const uint8_t occ = s == mapping::CellState::kOccupied ? 1 : 0;
  const auto [it, inserted] =
      index_.try_emplace(mapping::packKey(k), static_cast<uint32_t>(history_.keys.size()));
  if (inserted) {
    history_.keys.push_back(k);
    history_.known_at.push_back(time_index);
    history_.first_occupied.push_back(occ);
    occupied_now_.push_back(occ);
  } else if (occupied_now_[it->second] != occ) {
    // The current state differs from the recorded one (a cell listed several times in the log
    // is compared once against its current state, so one call gives at most one change).
    const uint32_t c = it->second;
    occupied_now_[c] = occ;
    if (history_.known_at[c] == time_index) {
      history_.first_occupied[c] = occ;  // a second call at the same time: still its first state
      return;
    }
    // A flip already recorded at this time (same-time calls) is undone instead of doubled.
    for (size_t f = history_.flip_cell.size(); f-- > 0 && history_.flip_at[f] == time_index;) {
      if (history_.flip_cell[f] == c) {
        history_.flip_cell.erase(history_.flip_cell.begin() + static_cast<std::ptrdiff_t>(f));
        history_.flip_at.erase(history_.flip_at.begin() + static_cast<std::ptrdiff_t>(f));
        return;
      }
    }
    history_.flip_cell.push_back(c);
    history_.flip_at.push_back(time_index);
  }
}

void MapHistoryRecorder::record(const mapping::OccupancyMap& map, double t_s) {
  if (!map.changeLogCovers(cursor_)) {
    throw InvalidArgument(
        "MapHistoryRecorder: the map's change log no longer covers the recorder's cursor "
        "(trimmed past it, cleared, or logging turned off)");
  }
  if (!history_.times_s.empty() && t_s < history_.times_s.back()) {
    throw InvalidArgument("MapHistoryRecorder: time goes back (" + std::to_string(t_s) + " s < " +
                          std::to_string(history_.times_s.back()) + " s)");
  }
  const uint64_t end = map.changeLogEnd();
  if (end == cursor_) return;
  // A new recording time, unless this call shares the last one's time.
  const bool same_time = !history_.times_s.empty() && history_.times_s.back() == t_s;
  if (!same_time) history_.times_s.push_back(t_s);
  const uint32_t ti = static_cast<uint32_t>(history_.times_s.size() - 1);
  const size_t flips_before = history_.flip_cell.size();
  const size_t cells_before = history_.keys.size();
  mapping::OccupancyMap::ConstAccessor acc(map);
  map.forEachStateChangeSince(cursor_,
                              [&](const mapping::VoxelKey& k) { note(k, acc.state(k), ti); });
  cursor_ = end;
  // A call that changed nothing after all (cells that flipped there and back) leaves no time.
  if (!same_time && history_.keys.size() == cells_before &&
      history_.flip_cell.size() == flips_before) {
    history_.times_s.pop_back();
  }
}

void writeMapHistory(const MapHistory& h, const std::string& path) {
  h.validate(path);
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(kMagic, sizeof kMagic);
    put(os, kVersion);
    put(os, kHeaderBytes);
    put(os, h.resolution_m);
    put(os, static_cast<uint64_t>(h.times_s.size()));
    put(os, static_cast<uint64_t>(h.keys.size()));
    put(os, static_cast<uint64_t>(h.flip_cell.size()));
    putArray(os, h.times_s);
    std::vector<int32_t> axis(h.keys.size());
    for (int a = 0; a < 3; ++a) {
      for (size_t i = 0; i < h.keys.size(); ++i) axis[i] = h.keys[i][a];
      putArray(os, axis);
    }
    putArray(os, h.known_at);
    putArray(os, h.flip_cell);
    putArray(os, h.flip_at);
    putArray(os, h.first_occupied);
  });
}

MapHistory readMapHistory(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open the map history");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": read error");
  Reader r(path, bytes);
  char magic[8];
  for (char& c : magic) c = r.get<char>("the magic");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) {
    throw ParseError(path, 0, "not a csqmi map history (magic is not CSQMIMH1)");
  }
  const uint32_t version = r.get<uint32_t>("the version");
  if (version != kVersion) {
    throw ParseError(path, 0,
                     "map history version " + std::to_string(version) +
                         " (this csqmi reads version " + std::to_string(kVersion) + ")");
  }
  const uint32_t header = r.get<uint32_t>("the header size");
  if (header < kHeaderBytes) throw ParseError(path, 0, "header size " + std::to_string(header));
  MapHistory h;
  h.resolution_m = r.get<double>("the resolution");
  const uint64_t n_t = r.get<uint64_t>("the number of times");
  const uint64_t n_c = r.get<uint64_t>("the number of cells");
  const uint64_t n_f = r.get<uint64_t>("the number of flips");
  if (n_c > std::numeric_limits<uint32_t>::max() || n_t > std::numeric_limits<uint32_t>::max()) {
    throw ParseError(path, 0,
                     "implausible counts (" + std::to_string(n_c) + " cells, " +
                         std::to_string(n_t) + " times)");
  }
  r.skipTo(header, "the header");
  r.getArray(&h.times_s, n_t, "times");
  std::vector<int32_t> axis[3];
  for (int a = 0; a < 3; ++a)
    r.getArray(&axis[a], n_c, a == 0 ? "key_x" : a == 1 ? "key_y" : "key_z");
  h.keys.resize(static_cast<size_t>(n_c));
  for (size_t i = 0; i < h.keys.size(); ++i) h.keys[i] = {axis[0][i], axis[1][i], axis[2][i]};
  r.getArray(&h.known_at, n_c, "known_at");
  r.getArray(&h.flip_cell, n_f, "flip_cell");
  r.getArray(&h.flip_at, n_f, "flip_at");
  r.getArray(&h.first_occupied, n_c, "first_occupied");
  if (r.pos() != bytes.size()) {
    throw ParseError(path, 0,
                     "" + std::to_string(bytes.size() - r.pos()) + " bytes after the last section");
  }
  h.validate(path);
  return h;
}

}  // namespace csqmi::sim
