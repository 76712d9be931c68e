#pragma once
// Internal: an uninitialized array for the mapper's large scratch data. Big blocks are 2 MiB aligned and
// advised for transparent huge pages: on the project's VMs a first-touch 4 KiB page fault costs ~6 us, which
// made page faults a third of a 1e6-point DBSCAN (docs/design/mapper.md "Memory"). Only trivially copyable T.
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace host::mapper::detail {

void* allocate_scratch(size_t bytes, size_t& reserved_bytes);
void free_scratch(void* p, size_t reserved_bytes) noexcept;

template <class T>
class Buffer {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

public:
    Buffer() = default;
    explicit Buffer(size_t n) { resize(n); }
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;
    Buffer(Buffer&& o) noexcept { swap(o); }
    Buffer& operator=(Buffer&& o) noexcept {
        Buffer(std::move(o)).swap(*this);
        return *this;
    }
    ~Buffer() { free_scratch(data_, reserved_); }

    // Contents are unspecified after a resize that grows past the capacity.
    void resize(size_t n) {
        if (n * sizeof(T) > reserved_) {
            free_scratch(data_, reserved_);
            data_ = nullptr;
            reserved_ = 0;
            data_ = static_cast<T*>(allocate_scratch(n * sizeof(T), reserved_));
        }
        size_ = n;
    }
    void swap(Buffer& o) noexcept {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        std::swap(reserved_, o.reserved_);
    }
    T* data() { return data_; }
    const T* data() const { return data_; }
    size_t size() const { return size_; }
    T& operator[](size_t i) { return data_[i]; }
    const T& operator[](size_t i) const { return data_[i]; }
    T* begin() { return data_; }
    T* end() { return data_ + size_; }
    const T* begin() const { return data_; }
    const T* end() const { return data_ + size_; }

private:
    T* data_ = nullptr;
    size_t size_ = 0;
    size_t reserved_ = 0;
};

}  // namespace host::mapper::detail
