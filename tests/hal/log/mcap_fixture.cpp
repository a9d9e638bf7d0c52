// Writes the MCAP files that the node validator (tools/mcap-validate) checks in
// ctest: log_zstd.mcap, log_none.mcap with their EXPECTED.json files, a copy with
// a flipped chunk byte and an EXPECTED file with a wrong count (both must fail).
#include <cstdio>
#include <fstream>

#include "mcap_test_log.hpp"

int main(int argc, char** argv) {
  using namespace carenav::hal;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    auto save = [](const std::filesystem::path& p, const std::string& s) {
      std::ofstream out(p, std::ios::binary | std::ios::trunc);
      out << s;
      if (!out) throw std::runtime_error("cannot write " + p.string());
    };
    for (const auto& [name, c] : {std::pair{"zstd", McapCompression::kZstd}, std::pair{"none", McapCompression::kNone}}) {
      const auto log = test::write_test_log(dir / (std::string("log_") + name + ".mcap"), c, 16 * 1024, 400);
      const auto expected = log.expected(c == McapCompression::kZstd ? "zstd" : "");
      save(dir / (std::string("log_") + name + ".expected.json"), expected.dump(2));
      if (c == McapCompression::kNone) {
        auto wrong = expected;
        wrong["channels"][0]["message_count"] = wrong["channels"][0]["message_count"].get<int>() + 1;
        save(dir / "wrong_count.expected.json", wrong.dump(2));
        // Flip a byte in the middle of the first chunk's records (the first chunk
        // follows the Header, Schema and Channel records).
        std::string bytes(std::filesystem::file_size(dir / "log_none.mcap"), '\0');
        std::ifstream in(dir / "log_none.mcap", std::ios::binary);
        in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        const std::size_t at = bytes.find("\"ranges\":[");  // in a message, not the schema
        if (at == std::string::npos) throw std::runtime_error("no scan message in the fixture");
        bytes[at + 1] = 'R';
        save(dir / "flipped.mcap", bytes);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mcap_fixture: %s\n", e.what());
    return 1;
  }
  return 0;
}
