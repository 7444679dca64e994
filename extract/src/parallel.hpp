// Work split over threads in chunks whose results are put together in chunk order, so
// that what the extractor writes does not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace ut {
namespace extract {

// The thread count an option asks for: 0 is the hardware's, never less than 1.
inline int resolve_threads(int requested) {
    const int hw = static_cast<int>(std::thread::hardware_concurrency());
    return std::max(1, requested > 0 ? requested : hw);
}

// Calls work(worker, chunk) for every chunk in [0, chunks) on up to `threads` threads
// (worker in [0, threads), one thread per worker; worker 0 is the calling thread). Each
// chunk runs once, on one worker; chunks are taken in increasing order. An exception
// stops the taking of new chunks and the one of the lowest chunk is rethrown once all
// workers have stopped.
inline void for_each_chunk(int threads, std::size_t chunks, const std::function<void(int, std::size_t)> &work) {
    threads = std::max(1, std::min<int>(threads, static_cast<int>(std::min<std::size_t>(chunks, 1u << 16))));
    if (chunks == 0) return;
    if (threads == 1) {
        for (std::size_t c = 0; c < chunks; ++c) work(0, c);
        return;
    }
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::vector<std::exception_ptr> errors(chunks);
    auto run = [&](int worker) {
        for (;;) {
            if (failed.load(std::memory_order_relaxed)) return;
            const std::size_t c = next.fetch_add(1);
            if (c >= chunks) return;
            try {
                work(worker, c);
            } catch (...) {
                errors[c] = std::current_exception();
                failed = true;
                return;
            }
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (std::thread &t : pool) t.join();
    for (const std::exception_ptr &e : errors)
        if (e) std::rethrow_exception(e);
}

// The number of chunks of `size` items, chunk_items at a time.
inline std::size_t chunk_count(std::size_t size, std::size_t chunk_items) {
    return (size + chunk_items - 1) / chunk_items;
}

}  // namespace extract
}  // namespace ut
