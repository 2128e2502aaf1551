// Damages one field of one row of a compound dataset in place: the tests'
// way of making an .ecm.h5 file a reader must reject.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdint>
#include <string>

namespace tecm::test {

/// Overwrites field `field` (u32) of row `row` of a compound dataset.
inline void poke_u32(const std::string& path, const char* dataset, const char* field, hsize_t row,
                     std::uint32_t value) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, dataset, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  const hid_t t = H5Tcreate(H5T_COMPOUND, sizeof(std::uint32_t));
  H5Tinsert(t, field, 0, H5T_NATIVE_UINT32);
  const hid_t space = H5Dget_space(d);
  const hsize_t start[1] = {row}, count[1] = {1};
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  const hid_t mem = H5Screate_simple(1, count, nullptr);
  EXPECT_GE(H5Dwrite(d, t, mem, space, H5P_DEFAULT, &value), 0);
  H5Sclose(mem);
  H5Sclose(space);
  H5Tclose(t);
  H5Dclose(d);
  H5Fclose(f);
}

}  // namespace tecm::test
