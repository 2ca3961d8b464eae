// The OpenCL runtime wrapper (see cl_runtime.h). Devices are numbered across platforms in the
// order the ICD loader lists them, as FluidX3D picks a device by one id.
#include "solver/cl/cl_runtime.h"

#include <cstdlib>
#include <cstring>
#include <sstream>

#include "solver/cl/cl_kernel_sources.h"

namespace stoke {

const char* clErrorName(int code)
{
    switch (code) {
    case CL_SUCCESS: return "CL_SUCCESS";
    case CL_DEVICE_NOT_FOUND: return "CL_DEVICE_NOT_FOUND";
    case CL_DEVICE_NOT_AVAILABLE: return "CL_DEVICE_NOT_AVAILABLE";
    case CL_COMPILER_NOT_AVAILABLE: return "CL_COMPILER_NOT_AVAILABLE";
    case CL_MEM_OBJECT_ALLOCATION_FAILURE: return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
    case CL_OUT_OF_RESOURCES: return "CL_OUT_OF_RESOURCES";
    case CL_OUT_OF_HOST_MEMORY: return "CL_OUT_OF_HOST_MEMORY";
    case CL_BUILD_PROGRAM_FAILURE: return "CL_BUILD_PROGRAM_FAILURE";
    case CL_INVALID_VALUE: return "CL_INVALID_VALUE";
    case CL_INVALID_PLATFORM: return "CL_INVALID_PLATFORM";
    case CL_INVALID_DEVICE: return "CL_INVALID_DEVICE";
    case CL_INVALID_BUILD_OPTIONS: return "CL_INVALID_BUILD_OPTIONS";
    case CL_INVALID_KERNEL_NAME: return "CL_INVALID_KERNEL_NAME";
    case CL_INVALID_KERNEL_ARGS: return "CL_INVALID_KERNEL_ARGS";
    case CL_INVALID_ARG_INDEX: return "CL_INVALID_ARG_INDEX";
    case CL_INVALID_ARG_SIZE: return "CL_INVALID_ARG_SIZE";
    case CL_INVALID_ARG_VALUE: return "CL_INVALID_ARG_VALUE";
    case CL_INVALID_WORK_GROUP_SIZE: return "CL_INVALID_WORK_GROUP_SIZE";
    case CL_INVALID_WORK_ITEM_SIZE: return "CL_INVALID_WORK_ITEM_SIZE";
    case CL_INVALID_GLOBAL_WORK_SIZE: return "CL_INVALID_GLOBAL_WORK_SIZE";
    case CL_INVALID_BUFFER_SIZE: return "CL_INVALID_BUFFER_SIZE";
    case CL_INVALID_MEM_OBJECT: return "CL_INVALID_MEM_OBJECT";
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR";
    default: return "an unknown OpenCL error";
    }
}

void rethrowClError(const cl::Error& e, const std::string& what)
{
    throw ClError("OpenCL: " + what + ": " + e.what() + " failed with " + clErrorName(e.err()) + " (" +
                  std::to_string(e.err()) + ")");
}

namespace {

// Platforms, or none: the ICD loader reports "no platform" as an error.
std::vector<cl::Platform> platformsOrNone()
{
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        platforms.clear();
    }
    return platforms;
}

std::vector<cl::Device> devicesOf(const cl::Platform& p)
{
    std::vector<cl::Device> devices;
    try {
        p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
        devices.clear();  // CL_DEVICE_NOT_FOUND: a platform without devices (or PoCL without a cache)
    }
    return devices;
}

std::string trimmed(std::string s)
{
    while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
    return s;
}

ClDeviceInfo describe(const cl::Platform& p, const cl::Device& d, int pi, int di)
{
    ClDeviceInfo info;
    info.platform = pi;
    info.device = di;
    info.platformName = trimmed(p.getInfo<CL_PLATFORM_NAME>());
    info.platformVersion = trimmed(p.getInfo<CL_PLATFORM_VERSION>());
    info.name = trimmed(d.getInfo<CL_DEVICE_NAME>());
    info.vendor = trimmed(d.getInfo<CL_DEVICE_VENDOR>());
    info.version = trimmed(d.getInfo<CL_DEVICE_VERSION>());
    info.driver = trimmed(d.getInfo<CL_DRIVER_VERSION>());
    info.globalMemBytes = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
    info.maxAllocBytes = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
    info.localMemBytes = d.getInfo<CL_DEVICE_LOCAL_MEM_SIZE>();
    info.computeUnits = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
    info.clockMHz = d.getInfo<CL_DEVICE_MAX_CLOCK_FREQUENCY>();
    info.fp64 = d.getInfo<CL_DEVICE_EXTENSIONS>().find("cl_khr_fp64") != std::string::npos;
    return info;
}

}  // namespace

std::vector<ClDeviceInfo> listOpenClDevices()
{
    std::vector<ClDeviceInfo> out;
    const std::vector<cl::Platform> platforms = platformsOrNone();
    int index = 0;
    for (size_t p = 0; p < platforms.size(); ++p) {
        const std::vector<cl::Device> devices = devicesOf(platforms[p]);
        for (size_t d = 0; d < devices.size(); ++d, ++index)
            out.push_back(describe(platforms[p], devices[d], int(p), int(d)));
    }
    return out;
}

bool openClAvailable() { return !listOpenClDevices().empty(); }

ClRuntime::ClRuntime(int index)
{
    const std::vector<cl::Platform> platforms = platformsOrNone();
    if (platforms.empty())
        throw ClError("OpenCL: no OpenCL platform is installed (install a driver, e.g. pocl-opencl-icd; "
                      "PoCL also needs a writable POCL_CACHE_DIR or HOME)");
    int seen = 0;
    for (size_t p = 0; p < platforms.size(); ++p) {
        const std::vector<cl::Device> devices = devicesOf(platforms[p]);
        for (size_t d = 0; d < devices.size(); ++d, ++seen) {
            if (seen != index) continue;
            try {
                mDevice = devices[d];
                mInfo = describe(platforms[p], mDevice, int(p), int(d));
                mContext = cl::Context(mDevice);
                const char* prof = std::getenv("STOKE_CL_PROFILE");
                mProfiling = prof && std::strcmp(prof, "1") == 0;
                mQueue = cl::CommandQueue(mContext, mDevice, mProfiling ? CL_QUEUE_PROFILING_ENABLE : 0);
                const cl_device_fp_config fp = mDevice.getInfo<CL_DEVICE_SINGLE_FP_CONFIG>();
                mCorrectDivSqrt = (fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) != 0;
                mRows = (mDevice.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) != 0;
                if (const char* rows = std::getenv("STOKE_CL_ROWS")) mRows = std::strcmp(rows, "0") != 0;
                mHostMemory = (mDevice.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) != 0;
                if (const char* host = std::getenv("STOKE_CL_HOST_MEMORY"))
                    mHostMemory = mHostMemory && std::strcmp(host, "0") != 0;
            } catch (const cl::Error& e) {
                rethrowClError(e, "setting up device " + std::to_string(index) + " (" + mInfo.name + ")");
            }
            return;
        }
    }
    if (seen == 0)
        throw ClError("OpenCL: the installed platforms list no device (with PoCL, set POCL_CACHE_DIR to a "
                      "writable folder)");
    throw ClError("OpenCL: there is no device " + std::to_string(index) + "; " + std::to_string(seen) +
                  " device(s) exist, numbered from 0 (see `stoke devices`)");
}

namespace {

struct TrackedBuffer {
    std::shared_ptr<ClRuntime::ByteCount> count;
    size_t bytes;
};

void CL_CALLBACK bufferReleased(cl_mem, void* user)
{
    std::unique_ptr<TrackedBuffer> t(static_cast<TrackedBuffer*>(user));
    t->count->now -= t->bytes;
}

}  // namespace

void ClRuntime::trackBuffer(cl::Buffer& buffer, size_t bytes)
{
    auto t = std::make_unique<TrackedBuffer>(TrackedBuffer{mBufferBytes, bytes});
    if (clSetMemObjectDestructorCallback(buffer(), bufferReleased, t.get()) != CL_SUCCESS) return;
    t.release();
    const size_t now = (mBufferBytes->now += bytes);
    size_t peak = mBufferBytes->peak.load();
    while (now > peak && !mBufferBytes->peak.compare_exchange_weak(peak, now)) {
    }
}

void ClRuntime::finish()
{
    try {
        mQueue.finish();
    } catch (const cl::Error& e) {
        rethrowClError(e, "waiting for the queue");
    }
}

void ClRuntime::record(const cl::Kernel& k, const cl::Event& e)
{
    mEvents.emplace_back(k.getInfo<CL_KERNEL_FUNCTION_NAME>(), e);
}

std::map<std::string, ClRuntime::KernelTime> ClRuntime::takeKernelTimes()
{
    finish();
    std::map<std::string, KernelTime> out;
    for (auto& [name, e] : mEvents) {
        const cl_ulong t0 = e.getProfilingInfo<CL_PROFILING_COMMAND_START>();
        const cl_ulong t1 = e.getProfilingInfo<CL_PROFILING_COMMAND_END>();
        KernelTime& t = out[trimmed(name)];
        t.ms += double(t1 - t0) * 1e-6;
        ++t.launches;
    }
    mEvents.clear();
    return out;
}

std::string ClDefines::options() const
{
    std::string s;
    for (const auto& [name, value] : items) s += " -D" + name + "=" + value;
    return s;
}

namespace {

std::string embedded(const std::string& f)
{
    const char* text = findKernelSource(f.c_str());
    if (!text) throw ClError("OpenCL: no embedded kernel file \"" + f + "\"");
    return "#line 1 \"" + f + "\"\n" + text + "\n";
}

}  // namespace

ClProgram::ClProgram(ClRuntime& rt, const std::vector<std::string>& files, const ClDefines& defines)
{
    std::string source = embedded("layout.h") + embedded("common.cl");
    for (const std::string& f : files) {
        source += embedded(f);
        mWhat += (mWhat.empty() ? "" : ", ") + f;
    }
    build(rt, source, defines);
}

ClProgram::ClProgram(ClRuntime& rt, const std::string& name, const std::string& source, const ClDefines& defines)
{
    mWhat = name;
    build(rt, embedded("layout.h") + embedded("common.cl") + "#line 1 \"" + name + "\"\n" + source + "\n", defines);
}

void ClProgram::build(ClRuntime& rt, const std::string& source, const ClDefines& defines)
{
    // IEEE behaviour: no -cl-fast-relaxed-math or finite-math; FP_CONTRACT is off in common.cl; and
    // float division and sqrt correctly rounded where the device can, as the host's are.
    std::string options = "-cl-std=CL1.2" + defines.options() + " -DSTOKE_ROWS=" + (rt.rows() ? "1" : "0");
    if (rt.info().fp64) options += " -DSTOKE_HAS_FP64=1";
    if (rt.correctlyRoundedDivSqrt()) options += " -cl-fp32-correctly-rounded-divide-sqrt";
    try {
        mProgram = cl::Program(rt.context(), source);
    } catch (const cl::Error& e) {
        rethrowClError(e, "creating the program from " + mWhat);
    }
    try {
        mProgram.build(std::vector<cl::Device>{rt.device()}, options.c_str());
    } catch (const cl::Error& e) {
        std::string log;
        try {
            log = mProgram.getBuildInfo<CL_PROGRAM_BUILD_LOG>(rt.device());
        } catch (const cl::Error&) {
            log = "(the driver gave no build log)";
        }
        throw ClError("OpenCL: building the kernels " + mWhat + " for " + rt.info().name + " failed with " +
                      clErrorName(e.err()) + " (options: " + options + ")\nbuild log:\n" + log);
    }
}

cl::Kernel ClProgram::kernel(const char* name) const
{
    try {
        return cl::Kernel(mProgram, name);
    } catch (const cl::Error& e) {
        rethrowClError(e, std::string("creating kernel ") + name + " from " + mWhat);
    }
}

}  // namespace stoke
