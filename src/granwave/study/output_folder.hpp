#pragma once
// The output folder of a command, as one transaction: nothing there is lost, and a command's
// outputs land together or not at all.
//
//   lock        Every command that writes a folder holds an advisory lock on it for its whole
//               life (flock on FOLDER/.granwave.lock, which names the holder's PID; the kernel
//               releases it when the process dies). A second command on a locked folder is
//               refused (exit 2) with the PID that holds it.
//   own files   Without --force no command overwrites or deletes a file that it did not write
//               itself in this command. With --force it replaces only the files it recognises
//               as its own, by name AND by content (an HDF5 file's `format` attribute, a text
//               file's first line, a PNG's signature, a VTK file's granwave comment), and
//               touches nothing else in the folder.
//   staging     Outputs are written into FOLDER/.granwave-partial/COMMAND/ and moved into place by
//               commit() at the end, so a failed command leaves the folder as it was. An
//               interrupted wave run keeps its checkpoint (and the packing it started from)
//               there for `granwave run ... --resume`; anything else staged is removed.
//   temporaries Temporaries of dead processes (`NAME.tmp-PID`, `.granwave-write-test-PID`) are
//               removed by the next command on the folder, under the lock, only when their PID
//               is not alive.
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/io/config.hpp"
#include "granwave/packing/packing_file.hpp"

namespace granwave {

// How a file is recognised as granwave's own.
enum class OutputKind {
  Hdf5,  // its root attribute `format` equals the signature ("granwave-results", ...)
  Text,  // it starts with the signature
  Png,   // a PNG image (figures/*.png of known names)
  Vtk,   // a VTK XML file with granwave's comment in its first lines
};

struct OutputFile {
  std::string name;       // relative to the folder: "results.h5", "vtk/particles_0000.vtu"
  OutputKind kind = OutputKind::Hdf5;
  std::string signature;  // Hdf5: the format; Text: the first bytes
};

OutputFile hdf5_output(const std::string& name, const std::string& format);
OutputFile text_output(const std::string& name, const std::string& signature);
OutputFile png_output(const std::string& name);
OutputFile vtk_output(const std::string& name);

// Whether `path` is a file of this kind that granwave wrote (by content, not by name).
bool is_own_file(const std::filesystem::path& path, const OutputFile& output);

// The resolved case that `run` writes beside its results: never the name of an input.
inline constexpr const char* kResolvedCaseFile = "resolved.toml";
inline constexpr const char* kResolvedCaseHeader = "# granwave: the resolved case of this run";
// The resolved case as `run` writes it: the header line, then every key (io/config.hpp to_toml).
std::string resolved_case_text(const Config& config);
// The staging folder inside an output folder.
inline constexpr const char* kPartialFolder = ".granwave-partial";
inline constexpr const char* kLockFile = ".granwave.lock";

class OutputFolder {
 public:
  struct Settings {
    std::string command;           // "run", "relax", "analyse", "paper": its staging sub-folder
    std::string option = "--out";  // how the user named the folder, for messages ("" : analyse DIR)
    bool force = false;            // replace granwave's own outputs already there
    bool resume = false;           // continue the interrupted run kept in the partial folder
    bool create = true;            // create the folder when it is missing
    // Own files that the new outputs make stale (analysis.h5 beside new results): refused
    // without force like an output, removed by commit() with it.
    std::vector<OutputFile> stale;
    // Staged outputs that an interrupted run keeps with its checkpoint (the packing, VTK frames).
    std::vector<std::string> resumable;
    std::string checkpoint;        // the staged checkpoint's name ("" : the command has none)
  };

  // Creates the folder if allowed and missing, locks it, removes stale temporaries, and
  // refuses (Error, nothing touched) an output already there that may not be replaced.
  OutputFolder(std::filesystem::path folder, std::vector<OutputFile> outputs, Settings settings);
  // Without commit(): removes what this command staged (but an interrupted run's resumable
  // state), the partial folder if it is empty, and the folder itself if this command created
  // it and it is empty; then releases the lock.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& folder() const { return folder_; }
  // FOLDER/.granwave-partial/COMMAND: one staging folder a command (the lock lets one command
  // at a time write the folder, so what another of the same command left there is a dead one's).
  std::filesystem::path partial() const { return folder_ / kPartialFolder / settings_.command; }
  // Where to write `name` (one of the outputs) until commit(); creates its folder.
  std::filesystem::path stage(const std::string& name);
  // The staged file of an interrupted run (resume), or "" if there is none.
  std::filesystem::path staged_if_present(const std::string& name) const;
  // Removes the own stale files, moves every staged output into place, removes the staged
  // checkpoint and the partial folder. Throws Error if a move fails (what moved is said).
  void commit();

 private:
  void lock();
  void unlock();
  void remove_dead_temporaries() const;
  void check_outputs() const;
  void remove_leftovers() const;
  std::string label() const;

  std::filesystem::path folder_;
  std::vector<OutputFile> outputs_;
  Settings settings_;
  std::vector<std::string> staged_;
  bool created_ = false;
  bool committed_ = false;
  int lock_fd_ = -1;
};

// A wave run may start from a packing relaxed with the same lattice and contact stiffness only.
void check_packing_matches(const PackingInfo& info, const Config& config, const std::string& packing_file);

}  // namespace granwave
