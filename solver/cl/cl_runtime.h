// A small OpenCL runtime: platform and device selection by index, one context and in-order queue,
// programs built from the embedded kernels with -D defines, buffers of floats and bytes, and
// kernel launches. Errors are ClError with the driver's code and, for a build, its log (STYLE.md,
// convention 6); no platform at all is reported as such, never a crash. No fast-math flags: NaN
// checks and parity with the CPU need IEEE behaviour (issue 5).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/opencl.hpp>

namespace stoke {

class ClError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct ClDeviceInfo {
    int platform = 0, device = 0;  // indices as `--device` and `stoke devices` use them
    std::string platformName, platformVersion, name, vendor, version, driver;
    uint64_t globalMemBytes = 0, maxAllocBytes = 0, localMemBytes = 0;
    unsigned computeUnits = 0, clockMHz = 0;
    bool fp64 = false;
};

// Every device of every platform, in platform then device order; empty when there is no platform.
std::vector<ClDeviceInfo> listOpenClDevices();
// Whether at least one OpenCL device exists.
bool openClAvailable();

// The name of an OpenCL error code ("CL_OUT_OF_RESOURCES").
const char* clErrorName(int code);

class ClRuntime {
public:
    // Device `index` in listOpenClDevices() order. Throws ClError when there is no platform, no such
    // device, or the context cannot be made.
    explicit ClRuntime(int index = 0);

    const ClDeviceInfo& info() const { return mInfo; }
    cl::Context& context() { return mContext; }
    cl::CommandQueue& queue() { return mQueue; }
    cl::Device& device() { return mDevice; }
    // Whether the device rounds float division and sqrt correctly (then the build asks for it).
    bool correctlyRoundedDivSqrt() const { return mCorrectDivSqrt; }
    // Whether stencil kernels run one work-item per x-row (CPU devices such as PoCL, where a
    // work-item per sample costs 2 to 3 times more, docs/toolchain.md) or one per sample
    // (GPUs). Every program sees it as STOKE_ROWS; STOKE_CL_ROWS=0 or 1 overrides it.
    bool rows() const { return mRows; }
    // Whether the device computes in the host's memory (CPU devices such as PoCL): then a field's
    // buffer is made over its host array (CL_MEM_USE_HOST_PTR) instead of beside it, so it is held
    // once, and reading it back is a map, not a copy. STOKE_CL_HOST_MEMORY=0 turns it off (the
    // suite runs the GPUs' form, separate device memory, that way on PoCL).
    bool sharesHostMemory() const { return mHostMemory; }
    // The global range of a kernel over a field of sx by sy by sz samples in this form.
    cl::NDRange samples(int sx, int sy, int sz) const
    {
        return mRows ? cl::NDRange(size_t(sy), size_t(sz)) : cl::NDRange(size_t(sx), size_t(sy), size_t(sz));
    }

    void finish();

    // Per-kernel device time from OpenCL profiling events, for `stoke bench` and tuning. Off by
    // default; on when the environment sets STOKE_CL_PROFILE=1 (the queue is made with
    // CL_QUEUE_PROFILING_ENABLE), so a normal run keeps its unprofiled queue.
    bool profiling() const { return mProfiling; }
    void record(const cl::Kernel& k, const cl::Event& e);
    // Milliseconds and launches per kernel name since the last call (drains the queue first).
    struct KernelTime {
        double ms = 0.0;
        long launches = 0;
    };
    std::map<std::string, KernelTime> takeKernelTimes();

    // The bytes of the buffers made through ClBuffer that are alive now, and the most alive at
    // once since the runtime was made (released buffers are counted out by OpenCL's destructor
    // callback, whoever held the last handle).
    size_t bufferBytes() const { return mBufferBytes->now.load(); }
    size_t peakBufferBytes() const { return mBufferBytes->peak.load(); }
    void trackBuffer(cl::Buffer& buffer, size_t bytes);

    struct ByteCount {
        std::atomic<size_t> now{0}, peak{0};
    };

private:
    std::shared_ptr<ByteCount> mBufferBytes = std::make_shared<ByteCount>();
    ClDeviceInfo mInfo;
    bool mProfiling = false;
    std::vector<std::pair<std::string, cl::Event>> mEvents;
    cl::Device mDevice;
    cl::Context mContext;
    cl::CommandQueue mQueue;
    bool mCorrectDivSqrt = false;
    bool mHostMemory = false;
    bool mRows = false;
};

// Preprocessor defines for a program: -DNAME=VALUE.
struct ClDefines {
    std::vector<std::pair<std::string, std::string>> items;
    ClDefines& set(const std::string& name, long long value)
    {
        items.emplace_back(name, std::to_string(value));
        return *this;
    }
    ClDefines& set(const std::string& name, const std::string& value)
    {
        items.emplace_back(name, value);
        return *this;
    }
    std::string options() const;
};

// A program made of embedded files (layout.h and common.cl are always prepended) built for the
// runtime's device. Throws ClError naming the files with the full build log when it fails.
class ClProgram {
public:
    ClProgram(ClRuntime& rt, const std::vector<std::string>& files, const ClDefines& defines);
    // A program from source text (after layout.h and common.cl), named `name` in errors.
    ClProgram(ClRuntime& rt, const std::string& name, const std::string& source, const ClDefines& defines);
    cl::Kernel kernel(const char* name) const;
    const std::string& describe() const { return mWhat; }

private:
    void build(ClRuntime& rt, const std::string& source, const ClDefines& defines);
    cl::Program mProgram;
    std::string mWhat;
};

// Device memory for `count` elements of T.
template <typename T>
class ClBuffer {
public:
    ClBuffer() = default;
    ClBuffer(ClRuntime& rt, size_t count) : mCount(count)
    {
        mBuffer = cl::Buffer(rt.context(), CL_MEM_READ_WRITE, std::max<size_t>(count, 1) * sizeof(T));
        rt.trackBuffer(mBuffer, std::max<size_t>(count, 1) * sizeof(T));
    }
    // Over `host` (count elements that outlive the buffer) where the device shares host memory:
    // download(host) and upload(host) then only hand the memory between host and device.
    // Elsewhere a buffer of its own, as above.
    ClBuffer(ClRuntime& rt, size_t count, T* host) : mCount(count)
    {
        if (!rt.sharesHostMemory() || !host || count == 0) {
            *this = ClBuffer(rt, count);
            return;
        }
        mBuffer = cl::Buffer(rt.context(), CL_MEM_READ_WRITE | CL_MEM_USE_HOST_PTR, count * sizeof(T), host);
        rt.trackBuffer(mBuffer, count * sizeof(T));
        mHost = host;
    }
    size_t count() const { return mCount; }
    size_t bytes() const { return mCount * sizeof(T); }
    cl::Buffer& get() { return mBuffer; }
    const cl::Buffer& get() const { return mBuffer; }
    void upload(ClRuntime& rt, const T* host)
    {
        if (!mCount) return;
        if (host != mHost) {
            rt.queue().enqueueWriteBuffer(mBuffer, CL_TRUE, 0, bytes(), host);
            return;
        }
        // The host wrote the buffer's own memory: a map that keeps nothing of the device's, then
        // the unmap that hands it back.
        void* p = rt.queue().enqueueMapBuffer(mBuffer, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, bytes());
        if (p != mHost) std::memcpy(p, mHost, bytes());
        rt.queue().enqueueUnmapMemObject(mBuffer, p);
    }
    void download(ClRuntime& rt, T* host) const
    {
        if (!mCount) return;
        if (host != mHost) {
            rt.queue().enqueueReadBuffer(mBuffer, CL_TRUE, 0, bytes(), host);
            return;
        }
        // A read map brings the device's bits into the host memory the buffer was made over.
        void* p = rt.queue().enqueueMapBuffer(mBuffer, CL_TRUE, CL_MAP_READ, 0, bytes());
        if (p != mHost) std::memcpy(mHost, p, bytes());
        rt.queue().enqueueUnmapMemObject(mBuffer, p);
        rt.queue().finish();
    }
    // A handle on the same memory seen as its first `count` elements (scratch borrowed at a
    // smaller size, solver/cl/cl_scratch.h).
    ClBuffer view(size_t count) const
    {
        if (count > mCount) throw std::invalid_argument("ClBuffer::view: larger than the buffer");
        ClBuffer v = *this;
        v.mCount = count;
        return v;
    }
    void fill(ClRuntime& rt, T value)
    {
        if (mCount) rt.queue().enqueueFillBuffer(mBuffer, value, 0, bytes());
    }
    void copyFrom(ClRuntime& rt, const ClBuffer& src)
    {
        if (mCount) rt.queue().enqueueCopyBuffer(src.mBuffer, mBuffer, 0, 0, bytes());
    }
    void swap(ClBuffer& o)
    {
        std::swap(mBuffer, o.mBuffer);
        std::swap(mCount, o.mCount);
        std::swap(mHost, o.mHost);
    }

private:
    cl::Buffer mBuffer;
    size_t mCount = 0;
    T* mHost = nullptr;  // the host memory the buffer is made over, if any
};

using ClFloats = ClBuffer<float>;
using ClBytes = ClBuffer<uint8_t>;

// Sets the arguments in order and enqueues the kernel over `global` (local size chosen by the
// driver unless given).
template <typename... Args>
void launch(ClRuntime& rt, cl::Kernel& k, const cl::NDRange& global, const Args&... args)
{
    cl_uint i = 0;
    (k.setArg(i++, args), ...);
    if (!rt.profiling()) {
        rt.queue().enqueueNDRangeKernel(k, cl::NullRange, global, cl::NullRange);
        return;
    }
    cl::Event e;
    rt.queue().enqueueNDRangeKernel(k, cl::NullRange, global, cl::NullRange, nullptr, &e);
    rt.record(k, e);
}
template <typename... Args>
void launchLocal(ClRuntime& rt, cl::Kernel& k, const cl::NDRange& global, const cl::NDRange& local,
                 const Args&... args)
{
    cl_uint i = 0;
    (k.setArg(i++, args), ...);
    if (!rt.profiling()) {
        rt.queue().enqueueNDRangeKernel(k, cl::NullRange, global, local);
        return;
    }
    cl::Event e;
    rt.queue().enqueueNDRangeKernel(k, cl::NullRange, global, local, nullptr, &e);
    rt.record(k, e);
}

// Wraps a cl::Error from the C++ bindings into a ClError naming what was being done.
[[noreturn]] void rethrowClError(const cl::Error& e, const std::string& what);

}  // namespace stoke
