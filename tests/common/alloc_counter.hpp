// The counting global allocator of the no-allocation tests (alloc_counter.cpp, linked into a
// suite as the object library mmca_alloc_counter): every operator new of the test executable
// is counted. A test reads the count before and after the code under test:
//
//   const long before = mmca::test::allocation_count();
//   engine.wake(...);
//   CHECK(mmca::test::allocation_count() - before == 0);
#pragma once

namespace mmca::test {

/// Allocations by operator new (every replaceable form) since start, in all threads.
long allocation_count();
/// The same, in the calling thread only (immune to other threads' work).
long thread_allocation_count();

}  // namespace mmca::test
