#include <catch2/catch.hpp>

#include "hal/types/can_frame.hpp"

using erm::hal::CanFrame;
using erm::hal::dlc_from_length;
using erm::hal::is_valid;
using erm::hal::length_from_dlc;

TEST_CASE("DLC to length follows ISO 11898-1") {
  const int expected[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) REQUIRE(length_from_dlc(dlc) == expected[dlc]);
  REQUIRE(length_from_dlc(16) == 0xFF);
  REQUIRE(dlc_from_length(8) == 8);
  REQUIRE(dlc_from_length(9) == 9);    // 9 bytes need the 12-byte DLC
  REQUIRE(dlc_from_length(33) == 14);  // 48
  REQUIRE(dlc_from_length(64) == 15);
  REQUIRE(dlc_from_length(65) == 0xFF);
}

TEST_CASE("frame validity: identifiers, classic and FD lengths") {
  CanFrame f;
  f.id = 0x7FF;
  f.length = 8;
  REQUIRE(is_valid(f));
  f.id = 0x800;
  REQUIRE_FALSE(is_valid(f));  // needs an extended identifier
  f.extended_id = true;
  REQUIRE(is_valid(f));
  f.id = 0x2000'0000;
  REQUIRE_FALSE(is_valid(f));
  f.id = 0x123;
  f.length = 9;
  REQUIRE_FALSE(is_valid(f));  // classic CAN carries at most 8 bytes
  f.bit_rate_switch = true;
  f.length = 8;
  REQUIRE_FALSE(is_valid(f));  // BRS is an FD flag
  f.fd = true;
  REQUIRE(is_valid(f));
  f.length = 12;
  REQUIRE(is_valid(f));
  f.length = 13;
  REQUIRE_FALSE(is_valid(f));  // not an FD length
  f.length = 64;
  REQUIRE(is_valid(f));
}
